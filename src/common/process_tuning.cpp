#include "common/process_tuning.h"

#include <dlfcn.h>
#include <malloc.h>

#if __has_include(<gperftools/malloc_extension.h>)
#include <gperftools/malloc_extension.h>
#define HRSSM_HAVE_GPERFTOOLS_HEADER 1
#endif

namespace hrssm {
namespace {

// tcmalloc, when the program was linked with it (CMakeLists.txt) or it was preloaded: looked up
// at run time, so that the libraries never depend on it.
bool tcmalloc_loaded() { return dlsym(RTLD_DEFAULT, "tc_malloc") != nullptr; }

void tune_tcmalloc() {
#ifdef HRSSM_HAVE_GPERFTOOLS_HEADER
  using Instance = MallocExtension* (*)();
  auto instance = reinterpret_cast<Instance>(dlsym(RTLD_DEFAULT, "_ZN15MallocExtension8instanceEv"));
  // Release rate 0: freed spans stay mapped for reuse, as the glibc settings keep the heap
  // (paper-size hrssm step 4.42-4.83 -> 3.92-4.30 s against tcmalloc's default rate, same peak RSS).
  if (instance != nullptr) instance()->SetMemoryReleaseRate(0.0);
#endif
}

}  // namespace

void tune_allocator() {
  static const bool done = [] {
    if (tcmalloc_loaded()) {
      tune_tcmalloc();
      return true;
    }
    // Values explained in the header; M_MMAP_THRESHOLD's maximum on 64-bit glibc is 32 MiB.
    mallopt(M_MMAP_THRESHOLD, 32 << 20);
    mallopt(M_TRIM_THRESHOLD, 1 << 30);
    mallopt(M_TOP_PAD, 256 << 20);
    mallopt(M_MMAP_MAX, 0);  // no block bigger than the threshold is mapped on its own either
    return true;
  }();
  (void)done;
}

std::string malloc_name() { return tcmalloc_loaded() ? "tcmalloc" : "glibc"; }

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
