// Frame counts as users write them (common/frames.h) and lists in messages (common/join.h).
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "common/error.h"
#include "common/frames.h"
#include "common/join.h"

namespace hrssm {
namespace {

TEST(Frames, CountsAsUsersWriteThem) {
  EXPECT_EQ(parse_frames("1e5", "--at"), 100000);
  EXPECT_EQ(parse_frames("2.5e5", "--at"), 250000);
  EXPECT_EQ(parse_frames("250000", "--at"), 250000);
  EXPECT_EQ(parse_frames("0", "--at"), 0);
  for (const char* bad : {"", "1.5", "-1", "abc", "1e5x", "inf", "nan", "1e300"})
    EXPECT_THROW(parse_frames(bad, "--at"), UsageError) << bad;
  try {
    parse_frames("1.5", "--at");
  } catch (const UsageError& e) {
    EXPECT_NE(std::string(e.what()).find("--at '1.5'"), std::string::npos) << e.what();
  }
}

TEST(Frames, WholeNumbersOnlyBelowTwoToThe53) {
  EXPECT_EQ(whole_frames(250000.0, "2.5e5", "x"), 250000);
  EXPECT_EQ(whole_frames(9e15, "9e15", "x"), 9000000000000000);
  for (double bad : {-1.0, 0.5, 9.1e15, 1.0 / 0.0}) EXPECT_THROW(whole_frames(bad, "v", "x"), UsageError) << bad;
}

TEST(Join, PutsTheSeparatorBetweenItemsOnly) {
  EXPECT_EQ(join({}), "");
  EXPECT_EQ(join({"a"}), "a");
  EXPECT_EQ(join({"a", "b", "c"}), "a, b, c");
  EXPECT_EQ(join({"x", "", "y"}, " | "), "x |  | y");
}

}  // namespace
}  // namespace hrssm
