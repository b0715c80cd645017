#include "common/process_tuning.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>

namespace hrssm {
namespace {

constexpr size_t kMiB = size_t{1} << 20;

// The VmFlags line of the /proc/self/smaps entry that starts at `p`.
std::string vm_flags_of(const void* p) {
  std::ifstream smaps("/proc/self/smaps");
  std::ostringstream start;
  start << std::hex << reinterpret_cast<uintptr_t>(p) << "-";
  std::string line;
  bool in_entry = false;
  while (std::getline(smaps, line)) {
    if (line.rfind(start.str(), 0) == 0) in_entry = true;
    else if (in_entry && line.rfind("VmFlags:", 0) == 0) return line;
  }
  return "";
}

TEST(HugePages, SettingLineAllowsMadviseOnlyForAlwaysOrMadvise) {
  EXPECT_TRUE(huge_pages_setting_allows_madvise("always [madvise] never"));
  EXPECT_TRUE(huge_pages_setting_allows_madvise("[always] madvise never"));
  EXPECT_FALSE(huge_pages_setting_allows_madvise("always madvise [never]"));
  EXPECT_FALSE(huge_pages_setting_allows_madvise(""));
}

TEST(HugePages, ReservationIsFourTimesMemoryAndAQuarterOfAnAddressSpaceLimit) {
  constexpr size_t kGiB = size_t{1} << 30;
  EXPECT_EQ(huge_page_heap_reservation(24 * kGiB, 0), 96 * kGiB);
  EXPECT_EQ(huge_page_heap_reservation(8 * kGiB, 0), 64 * kGiB);  // at least 64 GiB
  EXPECT_EQ(huge_page_heap_reservation(0, 0), 64 * kGiB);         // memory unknown
  EXPECT_EQ(huge_page_heap_reservation(24 * kGiB, 16 * kGiB), 4 * kGiB);
  EXPECT_EQ(huge_page_heap_reservation(24 * kGiB, 1024 * kGiB), 96 * kGiB);
  EXPECT_EQ(huge_page_heap_reservation(24 * kGiB, 4 * kGiB), 1 * kGiB);
  EXPECT_EQ(huge_page_heap_reservation(24 * kGiB, 3 * kGiB), 0u);  // too tight: no huge pages
}

TEST(HugePages, HeapGrowsInOrderInWholeAlignedPages) {
  HugePageHeap heap(64 * kMiB);
  ASSERT_TRUE(heap.reserved());
  size_t granted = 0;
  char* a = static_cast<char*>(heap.grow(3 * kMiB + 1, 8192, &granted));
  ASSERT_NE(a, nullptr);
  EXPECT_EQ(reinterpret_cast<uintptr_t>(a) % (2 * kMiB), 0u);
  EXPECT_EQ(granted, 4 * kMiB);
  EXPECT_EQ(heap.used(), 4 * kMiB);
  std::memset(a, 0x5a, granted);  // every byte of the granted size is usable memory
  EXPECT_EQ(static_cast<unsigned char>(a[granted - 1]), 0x5a);
  // The next growth is adjacent (tcmalloc merges the two), and starts zeroed.
  char* b = static_cast<char*>(heap.grow(kMiB, 8192, &granted));
  ASSERT_EQ(b, a + 4 * kMiB);
  EXPECT_EQ(granted, 2 * kMiB);
  EXPECT_EQ(b[0], 0);
  // The advice is on the memory (smaps' "hg" flag) wherever the kernel has huge pages at all.
  if (transparent_huge_pages_enabled()) {
    EXPECT_NE(vm_flags_of(a).find(" hg"), std::string::npos) << vm_flags_of(a);
  }
}

TEST(HugePages, LargerAlignmentLeavesAGapAndTheRangeEnds) {
  HugePageHeap heap(32 * kMiB);
  ASSERT_TRUE(heap.reserved());
  size_t granted = 0;
  ASSERT_NE(heap.grow(1, 4096, &granted), nullptr);  // 2 MiB used
  char* p = static_cast<char*>(heap.grow(1, 8 * kMiB, &granted));
  ASSERT_NE(p, nullptr);
  EXPECT_EQ(reinterpret_cast<uintptr_t>(p) % (8 * kMiB), 0u);
  EXPECT_EQ(granted, 2 * kMiB);
  const size_t used = heap.used();
  EXPECT_GE(used, 4 * kMiB);
  EXPECT_LE(used, 10 * kMiB);
  // Bad requests and requests past the reservation are refused and take nothing.
  EXPECT_EQ(heap.grow(0, 4096, &granted), nullptr);
  EXPECT_EQ(heap.grow(kMiB, 3 * kMiB, &granted), nullptr);  // not a power of two
  EXPECT_EQ(heap.grow(32 * kMiB, 4096, &granted), nullptr);
  EXPECT_EQ(heap.used(), used);
  // What is left is still granted, to the byte; the size out-parameter is optional.
  EXPECT_NE(heap.grow(32 * kMiB - used, 4096, nullptr), nullptr);
  EXPECT_EQ(heap.used(), 32 * kMiB);
  EXPECT_EQ(heap.grow(1, 4096, &granted), nullptr);
}

}  // namespace
}  // namespace hrssm
