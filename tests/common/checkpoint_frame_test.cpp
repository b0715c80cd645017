#include "common/checkpoint_frame.h"

#include <gtest/gtest.h>

#include "common/error.h"

namespace hrssm {
namespace {

std::string error_of(const std::string& file) {
  bool legacy = false;
  try {
    checkpoint_frame_payload(file, "ck.pt", legacy);
  } catch (const UsageError& e) {
    return e.what();
  }
  return "";
}

// The frame moved here from train/checkpoint.cpp so that fuzz/fuzz_checkpoint can run it
// without LibTorch; train's checkpoint tests cover it through real files.
TEST(CheckpointFrame, PayloadComesBackAndDamageIsRefusedByName) {
  const std::string payload = "PK\x03\x04 pretend archive";
  const std::string file = checkpoint_frame_header(payload) + payload;
  ASSERT_EQ(file.size(), kCheckpointHeaderBytes + payload.size());
  bool legacy = true;
  EXPECT_EQ(checkpoint_frame_payload(file, "ck.pt", legacy), payload);
  EXPECT_FALSE(legacy);
  EXPECT_EQ(checkpoint_frame_payload(payload, "ck.pt", legacy), "");
  EXPECT_TRUE(legacy);

  EXPECT_NE(error_of("short").find("'ck.pt' is not an hrssm checkpoint (5 bytes, no header)"), std::string::npos);
  EXPECT_NE(error_of(file.substr(0, file.size() - 1)).find("truncated or damaged"), std::string::npos);
  std::string flipped = file;
  flipped.back() ^= 1;
  EXPECT_NE(error_of(flipped).find("is corrupt"), std::string::npos);
  std::string newer = file;
  newer[8] = 3;
  EXPECT_NE(error_of(newer).find("has format 3"), std::string::npos);
}

}  // namespace
}  // namespace hrssm
