#include "common/process_tuning.h"

#include <dlfcn.h>
#include <malloc.h>
#include <sys/mman.h>
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <cstdint>
#include <fstream>

#if __has_include(<gperftools/malloc_extension.h>)
#include <gperftools/malloc_extension.h>
#define HRSSM_HAVE_GPERFTOOLS_HEADER 1
// SysAllocator's destructor is defined in tcmalloc, which the libraries do not link (the program
// loads it): a weak empty definition (the base class holds nothing) lets every binary link; where
// tcmalloc is loaded either is the same. Ours is never destroyed.
__attribute__((weak)) SysAllocator::~SysAllocator() {}
#endif

namespace hrssm {
namespace {

// tcmalloc, when the program was linked with it (CMakeLists.txt) or it was preloaded: looked up
// at run time, so that the libraries never depend on it.
bool tcmalloc_loaded() { return dlsym(RTLD_DEFAULT, "tc_malloc") != nullptr; }

#ifdef HRSSM_HAVE_GPERFTOOLS_HEADER
// tcmalloc's source of memory (process_tuning.h): a HugePageHeap, else the allocator it had.
// Installed once and never destroyed (tcmalloc keeps using it until the process ends).
class HugePageSysAllocator : public SysAllocator {
 public:
  HugePageSysAllocator(HugePageHeap* heap, SysAllocator* fallback) : heap_(heap), fallback_(fallback) {}
  void* Alloc(size_t size, size_t* actual_size, size_t alignment) override {
    // Without actual_size tcmalloc could not use the rounding up to whole pages: such requests
    // (tcmalloc's page heap always passes it) keep the old allocator unless they are whole pages.
    if (actual_size != nullptr || size % HugePageHeap::kPage == 0) {
      if (void* p = heap_->grow(size, alignment, actual_size)) return p;
    }
    return fallback_ != nullptr ? fallback_->Alloc(size, actual_size, alignment) : nullptr;
  }

 private:
  HugePageHeap* heap_;
  SysAllocator* fallback_;
};

// huge_page_heap_reservation for this machine's memory and this process's address-space limit.
size_t heap_reservation() {
  const long pages = sysconf(_SC_PHYS_PAGES), page = sysconf(_SC_PAGE_SIZE);
  const size_t ram = pages > 0 && page > 0 ? static_cast<size_t>(pages) * static_cast<size_t>(page) : 0;
  rlimit limit{};
  const bool limited = getrlimit(RLIMIT_AS, &limit) == 0 && limit.rlim_cur != RLIM_INFINITY;
  return huge_page_heap_reservation(ram, limited ? static_cast<size_t>(limit.rlim_cur) : 0);
}
#endif

bool huge_pages_installed = false;

// x rounded up to a multiple of `to`, a power of two.
uintptr_t align_up(uintptr_t x, size_t to) { return (x + to - 1) & ~(uintptr_t{to} - 1); }

void tune_tcmalloc() {
#ifdef HRSSM_HAVE_GPERFTOOLS_HEADER
  using Instance = MallocExtension* (*)();
  auto instance = reinterpret_cast<Instance>(dlsym(RTLD_DEFAULT, "_ZN15MallocExtension8instanceEv"));
  if (instance == nullptr) return;
  // Release rate 0: freed spans stay mapped for reuse, as the glibc settings keep the heap
  // (paper-size hrssm step 4.42-4.83 -> 3.92-4.30 s against tcmalloc's default rate, same peak RSS).
  instance()->SetMemoryReleaseRate(0.0);
  const size_t reserve = heap_reservation();
  if (reserve > 0 && transparent_huge_pages_enabled()) {
    auto* heap = new HugePageHeap(reserve);
    if (!heap->reserved()) {
      delete heap;
      return;
    }
    MallocExtension* ext = instance();
    ext->SetSystemAllocator(new HugePageSysAllocator(heap, ext->GetSystemAllocator()));
    huge_pages_installed = true;
  }
#endif
}

}  // namespace

void tune_allocator() {
  static const bool done = [] {
    if (tcmalloc_loaded()) {
      tune_tcmalloc();
      return true;
    }
    // Why: the header. M_MMAP_THRESHOLD's maximum on 64-bit glibc is 32 MiB.
    mallopt(M_MMAP_THRESHOLD, 32 << 20);
    mallopt(M_TRIM_THRESHOLD, 1 << 30);
    mallopt(M_TOP_PAD, 256 << 20);
    mallopt(M_MMAP_MAX, 0);  // no block bigger than the threshold is mapped on its own either
    return true;
  }();
  (void)done;
}

std::string malloc_name() { return tcmalloc_loaded() ? "tcmalloc" : "glibc"; }

std::string malloc_description() { return malloc_name() + (huge_pages_installed ? ", huge pages" : ""); }

bool huge_pages_setting_allows_madvise(const std::string& line) {
  return line.find("[always]") != std::string::npos || line.find("[madvise]") != std::string::npos;
}

bool transparent_huge_pages_enabled() {
  std::ifstream f("/sys/kernel/mm/transparent_hugepage/enabled");
  std::string line;
  return std::getline(f, line) && huge_pages_setting_allows_madvise(line);
}

size_t huge_page_heap_reservation(size_t ram, size_t address_space_limit) {
  size_t reserve = std::max(size_t{64} << 30, 4 * ram);
  if (address_space_limit == 0) return reserve;
  reserve = std::min(reserve, address_space_limit / 4);
  return reserve < (size_t{1} << 30) ? 0 : reserve;
}

HugePageHeap::HugePageHeap(size_t reserve) {
  const size_t length = align_up(reserve, kPage);
  if (length == 0) return;
  // One page more, to start at a page boundary; PROT_NONE and MAP_NORESERVE: no memory, no commit.
  void* raw = mmap(nullptr, length + kPage, PROT_NONE, MAP_PRIVATE | MAP_ANONYMOUS | MAP_NORESERVE, -1, 0);
  if (raw == MAP_FAILED) return;
  const uintptr_t start = reinterpret_cast<uintptr_t>(raw);
  const uintptr_t aligned = align_up(start, kPage);
  if (aligned > start) munmap(raw, aligned - start);
  const uintptr_t end = start + length + kPage;
  if (end > aligned + length) munmap(reinterpret_cast<void*>(aligned + length), end - (aligned + length));
  base_ = reinterpret_cast<char*>(aligned);
  size_ = length;
}

HugePageHeap::~HugePageHeap() {
  if (base_ != nullptr) munmap(base_, size_);
}

void* HugePageHeap::grow(size_t size, size_t alignment, size_t* granted) {
  const size_t align = std::max(alignment, kPage);
  if (base_ == nullptr || size == 0 || (align & (align - 1)) != 0) return nullptr;
  const size_t length = align_up(size, kPage);
  const uintptr_t base = reinterpret_cast<uintptr_t>(base_);
  const size_t offset = align_up(base + next_, align) - base;
  if (length < size || offset > size_ || length > size_ - offset) return nullptr;
  char* p = base_ + offset;
  if (mprotect(p, length, PROT_READ | PROT_WRITE) != 0) return nullptr;
  // Advice only: where the kernel declines, the memory is still good on small pages.
  madvise(p, length, MADV_HUGEPAGE);
  next_ = offset + length;
  if (granted != nullptr) *granted = length;
  return p;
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
