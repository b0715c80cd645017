// Process-wide settings that make LibTorch's CPU training step fast on small machines.
//
// Measured on the 2-core development machine with `bench_train_step 1 small 2` (whole-process wall
// time, medians of 3 runs; README "Performance"):
//   - glibc's default malloc hands every freed block above its (adaptive) mmap threshold back to the
//     kernel, so each training step re-faults hundreds of MiB of fresh pages: a third of the step
//     was system time. A fixed 32 MiB mmap threshold, a 1 GiB trim threshold and 256 MiB of top pad
//     keep the step's working set mapped: 1.30x faster, peak RSS unchanged.
//   - glibc caps the mmap threshold at 32 MiB, so blocks above it (the conv activations of a
//     16x64 batch, 67 MB each) were still mapped and unmapped on every use, and each use
//     faulted its pages in again: an elementwise product of two such tensors took 154 ms instead
//     of 10.5 ms. M_MMAP_MAX 0 serves them from the heap as well, where freed blocks are reused:
//     bench_train_step at reference small sizes, B16xT64, 2 threads: dreamerv3 1.99 -> 1.41-1.67 s,
//     hrssm 1.18-1.35 -> 1.06-1.13 s per step, peak RSS 1.55 -> 1.50-1.60 GiB. (Transparent huge
//     pages for the heap, glibc.malloc.hugetlb=1, gave no further gain and are not used.)
//   - OpenBLAS built with pthreads keeps its own thread pool next to LibTorch's OpenMP pool; on 2
//     cores the two fight (1.30x slower with both at 2 threads). The OpenMP build of OpenBLAS
//     shares LibTorch's pool and is 1.21x faster again, so scripts/install-deps.sh selects it;
//     with the pthread build we fall back to a single-threaded BLAS.
#pragma once

#include <string>

namespace hrssm {

// Applies the allocator settings above (idempotent; call at the top of main). With tcmalloc
// loaded (the hrssm program and the benches link it when it is installed, CMakeLists.txt: it
// fragments less than glibc's heap, whose arena grew to twice the step's live peak), glibc's
// settings do not apply; tcmalloc keeps its freed memory mapped instead (release rate 0).
void tune_allocator();

// "tcmalloc" or "glibc": which malloc this process runs on.
std::string malloc_name();

// Which OpenBLAS is loaded: "openmp", "pthread", "sequential" or "none" (another BLAS, or none).
std::string blas_threading();

// With a pthread OpenBLAS: pins its pool to one thread (see above). No-op otherwise.
void configure_blas_threads();

}  // namespace hrssm
