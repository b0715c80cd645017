// Process-wide settings that make LibTorch's CPU training step fast on small machines; each was
// measured against the binary before it (docs/changelog.md, "Training step" and the process
// settings' table):
//   - glibc's malloc hands every freed block above its adaptive mmap threshold back to the kernel,
//     so each step re-faults its working set: fixed mmap / trim thresholds and a top pad keep it
//     mapped, and M_MMAP_MAX 0 serves blocks above the 32 MiB cap (conv maps) from the heap too.
//   - A pthread OpenBLAS keeps its own thread pool next to LibTorch's OpenMP pool and the two
//     fight on few cores: the OpenMP build shares LibTorch's pool (scripts/install-deps.sh
//     selects it); with the pthread build, BLAS runs on one thread.
//   - Page faults are costly on a VM, and the op that first writes memory the heap has just grown
//     by pays them. tcmalloc therefore grows its heap through a HugePageHeap (2 MiB pieces marked
//     MADV_HUGEPAGE, in order), which the kernel backs with huge pages where transparent huge
//     pages are "always" or "madvise" (Debian's default); elsewhere, or when the reservation
//     fails, through its own allocator.
#pragma once

#include <cstddef>
#include <string>

namespace hrssm {

// Applies the allocator settings above (idempotent; call at the top of main). With tcmalloc
// loaded (the hrssm program and the benches link it when it is installed, CMakeLists.txt: it
// fragments less than glibc's heap, whose arena grew to twice the step's live peak), glibc's
// settings do not apply; tcmalloc keeps its freed memory mapped instead (release rate 0).
void tune_allocator();

// "tcmalloc" or "glibc": which malloc this process runs on.
std::string malloc_name();

// What `hrssm train` prints: malloc_name(), with ", huge pages" where tcmalloc's heap is on
// huge-page mappings (tune_allocator installed them).
std::string malloc_description();

// Whether the kernel backs MADV_HUGEPAGE mappings with transparent huge pages: its setting
// (/sys/kernel/mm/transparent_hugepage/enabled) is "always" or "madvise".
bool transparent_huge_pages_enabled();
// The same from that file's line ("always [madvise] never": the bracketed word is the setting).
bool huge_pages_setting_allows_madvise(const std::string& line);

// The address space tune_allocator reserves for tcmalloc's heap (HugePageHeap) on a machine with
// `ram` bytes of memory: 4x that, at least 64 GiB (address space only: the kernel charges nothing
// for the part never made writable). Under an address-space limit (ulimit -v; 0: none) a quarter
// of it at most, so that the rest of the process (thread stacks, a GPU runtime's mappings) keeps
// room; 0, no huge pages, when that quarter is under 1 GiB.
size_t huge_page_heap_reservation(size_t ram, size_t address_space_limit);

// The address range tcmalloc's heap grows through (tune_allocator): reserved once, without memory
// behind it, and handed out in order, as sbrk does, so that consecutive growths are adjacent and
// tcmalloc merges a free span at the end of one with the next (separate mappings fragment the
// heap; docs/performance.md, "Tried and dropped"). Each growth is made writable and marked
// MADV_HUGEPAGE, in whole 2 MiB pages aligned to 2 MiB. Not thread-safe: tcmalloc calls its system
// allocator under its own lock. Calls no malloc.
class HugePageHeap {
 public:
  static constexpr size_t kPage = size_t{2} << 20;

  // Reserves `reserve` bytes of address space (rounded up to whole pages); reserved() is false
  // when the kernel refuses (an address-space limit, say).
  explicit HugePageHeap(size_t reserve);
  ~HugePageHeap();
  HugePageHeap(const HugePageHeap&) = delete;
  HugePageHeap& operator=(const HugePageHeap&) = delete;

  bool reserved() const { return base_ != nullptr; }
  // The next `size` bytes (rounded up to whole pages) at an address aligned to `alignment` (a
  // power of two; at least a page); `*granted` (if not null) is the rounded size. nullptr when
  // the request is bad or the range is used up (the caller falls back to another allocator).
  void* grow(size_t size, size_t alignment, size_t* granted);
  // Bytes handed out so far, alignment gaps included.
  size_t used() const { return next_; }

 private:
  char* base_ = nullptr;
  size_t size_ = 0, next_ = 0;
};

// Which OpenBLAS is loaded: "openmp", "pthread", "sequential" or "none" (another BLAS, or none).
std::string blas_threading();

// With a pthread OpenBLAS: pins its pool to one thread (see above). No-op otherwise.
void configure_blas_threads();

}  // namespace hrssm
