#include "common/rng_json.h"

#include <gtest/gtest.h>

#include "common/error.h"

namespace hrssm {
namespace {

std::string error_of(const std::string& json_text) {
  Rng rng(1);
  try {
    rng_from_json(nlohmann::json::parse(json_text), rng);
  } catch (const UsageError& e) {
    return e.what();
  }
  return "";
}

TEST(RngJson, RoundTripsExactly) {
  Rng a(7);
  a.normal();  // leaves a cached spare
  Rng b(0);
  rng_from_json(rng_to_json(a), b);
  EXPECT_TRUE(a.state() == b.state());
  EXPECT_EQ(a.next_u64(), b.next_u64());
}

// Minimised crashers of fuzz/fuzz_checkpoint and fuzz/fuzz_replay_index (fuzz/regressions/):
// a state of the wrong type escaped as nlohmann::json's type_error (an internal error, exit 1)
// and a float word was cast to uint64_t unchecked (undefined behaviour, UBSan's report).
TEST(RngJson, FuzzFoundDamagedStatesAreUsageErrors) {
  EXPECT_NE(error_of(R"({"s": 1})").find("'s' is not an array of 4 words"), std::string::npos);
  EXPECT_NE(error_of(R"({"s": [1e30, 0, 0, 0], "seed": 0, "has_spare": false, "spare_bits": 0})")
                .find("'s' is not an unsigned 64-bit integer"),
            std::string::npos);
  EXPECT_NE(error_of(R"({"s": [1, 2, 3, 4], "seed": -1, "has_spare": false, "spare_bits": 0})").find("'seed'"),
            std::string::npos);
  EXPECT_NE(error_of(R"({"s": [1, 2, 3, 4], "seed": 0, "has_spare": 1, "spare_bits": 0})").find("has_spare"),
            std::string::npos);
  EXPECT_NE(error_of(R"({"s": [1, 2, 3, 4], "seed": 0})").find("lacks 'has_spare'"), std::string::npos);
  EXPECT_NE(error_of("[1, 2]").find("lacks 's'"), std::string::npos);
}

}  // namespace
}  // namespace hrssm
