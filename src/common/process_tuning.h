// Process-wide settings that make LibTorch's CPU training step fast on small machines.
//
// Measured on the 2-core development machine with `bench_train_step 1 small 2` (whole-process wall
// time, medians of 3 runs; README "Performance"):
//   - glibc's default malloc hands every freed block above its (adaptive) mmap threshold back to the
//     kernel, so each training step re-faults hundreds of MiB of fresh pages: a third of the step
//     was system time. A fixed 32 MiB mmap threshold, a 1 GiB trim threshold and 256 MiB of top pad
//     keep the step's working set mapped: 1.30x faster, peak RSS unchanged.
//   - OpenBLAS built with pthreads keeps its own thread pool next to LibTorch's OpenMP pool; on 2
//     cores the two fight (1.30x slower with both at 2 threads). The OpenMP build of OpenBLAS
//     shares LibTorch's pool and is 1.21x faster again, so scripts/install-deps.sh selects it;
//     with the pthread build we fall back to a single-threaded BLAS.
#pragma once

#include <string>

namespace hrssm {

// Applies the allocator settings above (idempotent; call at the top of main).
void tune_allocator();

// Which OpenBLAS is loaded: "openmp", "pthread", "sequential" or "none" (another BLAS, or none).
std::string blas_threading();

// With a pthread OpenBLAS: pins its pool to one thread (see above). No-op otherwise.
void configure_blas_threads();

}  // namespace hrssm
