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
//   - A page fault costs 8-9 us per 4 KiB page on the development machine's VM (a first touch of
//     16 MiB: 34 ms; on transparent huge pages 0.5-0.9 ms). Each time the heap grows, the op
//     that first writes the new memory pays for it: in a process's first two steps the encoder's
//     conv backward took 21-24 ms instead of 2.8 (reference small sizes, 8x32; `perf record -e
//     page-faults`: 4096 faults in its kernel), and start-up took 72k faults. tcmalloc therefore
//     grows its heap through a HugePageHeap (2 MiB pieces marked MADV_HUGEPAGE, in order), which
//     the kernel backs with huge pages where transparent huge pages are "always" or "madvise"
//     (Debian's default); elsewhere, or when the reservation fails, through its own allocator.
//     21k faults instead of 72k; bench/ab_train_step.sh: paper dreamerv3 3.73 -> 3.45 s, hrssm
//     2.92 -> 2.79 s, peak RSS 1514 -> 1502 MiB (README "Performance"). Memory new to the process
//     still costs on huge pages (that conv backward: 17-18 ms in the first two steps).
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
// tcmalloc merges a free span at the end of one with the next (separate mappings fragmented the
// heap: paper hrssm grew to 1593 MiB instead of 1442). Each growth is made writable and marked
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
