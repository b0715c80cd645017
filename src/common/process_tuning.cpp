#include "common/process_tuning.h"

#include <dlfcn.h>
#include <malloc.h>

namespace hrssm {

void tune_allocator() {
  static const bool done = [] {
    // Values explained in the header; M_MMAP_THRESHOLD's maximum on 64-bit glibc is 32 MiB.
    mallopt(M_MMAP_THRESHOLD, 32 << 20);
    mallopt(M_TRIM_THRESHOLD, 1 << 30);
    mallopt(M_TOP_PAD, 256 << 20);
    mallopt(M_MMAP_MAX, 0);  // no block bigger than the threshold is mapped on its own either
    return true;
  }();
  (void)done;
}

namespace {

// OpenBLAS's own query: 0 sequential, 1 pthreads, 2 OpenMP. Looked up at run time because the
// BLAS is reached through LibTorch (libblas.so.3 alternative), not linked by us.
int openblas_parallel_mode() {
  using Fn = int (*)();
  auto fn = reinterpret_cast<Fn>(dlsym(RTLD_DEFAULT, "openblas_get_parallel"));
  return fn ? fn() : -1;
}

}  // namespace

std::string blas_threading() {
  switch (openblas_parallel_mode()) {
    case 0: return "sequential";
    case 1: return "pthread";
    case 2: return "openmp";
    default: return "none";
  }
}

void configure_blas_threads() {
  if (openblas_parallel_mode() != 1) return;
  using Fn = void (*)(int);
  auto set = reinterpret_cast<Fn>(dlsym(RTLD_DEFAULT, "openblas_set_num_threads"));
  if (set) set(1);
}

}  // namespace hrssm
