#include <gtest/gtest.h>

#include "train/every.h"

namespace hrssm::train {
namespace {

TEST(Every, FirstCallAnchorsThenCountsWholePeriods) {
  // One gradient step every 2 policy steps, called every 4 policy steps (4 envs): 1, then 2 per call.
  Every every(2.0);
  EXPECT_EQ(every(100), 1);
  EXPECT_EQ(every(104), 2);
  EXPECT_EQ(every(108), 2);
  EXPECT_EQ(every(109), 0);
  EXPECT_EQ(every(110), 1);
}

TEST(Every, FractionalPeriodsAccumulate) {
  Every every(2.5);
  every(0);
  int64_t total = 0;
  for (int64_t s = 1; s <= 100; ++s) total += every(s);
  EXPECT_EQ(total, 40);
}

TEST(Every, ZeroPeriodNeverFiresAndStateRestores) {
  Every off(0.0);
  EXPECT_EQ(off(10), 0);
  Every a(3.0);
  a(5);
  a(12);
  Every b(3.0);
  b.restore(a.anchored(), a.last());
  EXPECT_EQ(a(20), b(20));
}

}  // namespace
}  // namespace hrssm::train
