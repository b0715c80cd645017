#include "train/tfevents.h"

#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>

#include "common/crc32c.h"
#include "support/scratch_files.h"

namespace hrssm::train {
namespace {

namespace fs = std::filesystem;

fs::path fresh_dir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

TEST(Crc32c, KnownVectors) {
  EXPECT_EQ(crc32c("123456789", 9), 0xE3069283u);
  EXPECT_EQ(crc32c("", 0), 0u);
  // RFC 3720 (iSCSI) B.4: 32 bytes of zeros and of 0xFF.
  const std::string zeros(32, '\0'), ones(32, '\xff');
  EXPECT_EQ(crc32c(zeros.data(), zeros.size()), 0x8A9136AAu);
  EXPECT_EQ(crc32c(ones.data(), ones.size()), 0x62A8AB43u);
  std::string ascending(32, '\0');
  for (int i = 0; i < 32; ++i) ascending[i] = static_cast<char>(i);
  EXPECT_EQ(crc32c(ascending.data(), ascending.size()), 0x46DD794Eu);
  // Incremental use equals one pass.
  EXPECT_EQ(crc32c("6789", 4, crc32c("12345", 5)), 0xE3069283u);
}

TEST(Crc32c, MaskMatchesTheTfRecordDefinition) {
  const uint32_t crc = 0xE3069283u;
  const uint32_t expected = ((crc >> 15) | (crc << 17)) + 0xa282ead8u;
  EXPECT_EQ(masked_crc32c("123456789", 9), expected);
}

TEST(TfEvents, EventEncodingIsTheProtobufWireFormat) {
  TfEvent e;
  e.wall_time = 1.5;
  e.step = 300;
  e.scalars = {{"a", 2.0f}};
  const std::string bytes = encode_event(e);
  // 09 <double 1.5> 10 <varint 300 = ac 02> 2a 0a [0a 08 [0a 01 'a' 15 <float 2.0>]]
  const std::string expected = std::string("\x09", 1) + std::string("\x00\x00\x00\x00\x00\x00\xf8\x3f", 8) +
                               std::string("\x10\xac\x02", 3) + std::string("\x2a\x0a\x0a\x08\x0a\x01" "a" "\x15", 8) +
                               std::string("\x00\x00\x00\x40", 4);
  EXPECT_EQ(bytes, expected);
  const TfEvent back = decode_event(bytes);
  EXPECT_EQ(back.wall_time, 1.5);
  EXPECT_EQ(back.step, 300);
  ASSERT_EQ(back.scalars.size(), 1u);
  EXPECT_EQ(back.scalars[0].first, "a");
  EXPECT_EQ(back.scalars[0].second, 2.0f);
}

TEST(TfEvents, WriterOutputReadsBackWithValidCrcs) {
  const fs::path dir = fresh_dir("hrssm_tfevents_test");
  std::string path;
  {
    TfEventWriter w(dir.string());
    path = w.path();
    w.write_scalars(5000, {{"train/return", 12.5f}, {"model_loss", -0.25f}});
    w.write_scalars(10000, {{"train/return", 30.0f}});
  }
  EXPECT_EQ(fs::path(path).filename().string().rfind("events.out.tfevents.", 0), 0u);
  const auto events = read_tfevents(path);
  ASSERT_EQ(events.size(), 3u);
  EXPECT_EQ(events[0].file_version, "brain.Event:2");
  EXPECT_GT(events[0].wall_time, 1.6e9);
  EXPECT_EQ(events[1].step, 5000);
  ASSERT_EQ(events[1].scalars.size(), 2u);
  EXPECT_EQ(events[1].scalars[0], (std::pair<std::string, float>{"train/return", 12.5f}));
  EXPECT_EQ(events[1].scalars[1], (std::pair<std::string, float>{"model_loss", -0.25f}));
  EXPECT_EQ(events[2].step, 10000);
  EXPECT_EQ(events[2].scalars[0].second, 30.0f);
  EXPECT_GE(events[2].wall_time, events[1].wall_time);

  // Flip one byte of the last record's payload: the data CRC catches it.
  std::string bytes = test_support::read_all(path);
  bytes[bytes.size() - 6] ^= 0x01;
  const std::string corrupt = (dir / "corrupt").string();
  std::ofstream(corrupt, std::ios::binary) << bytes;
  EXPECT_THROW(read_tfevents(corrupt), std::runtime_error);
  // Corrupt the first length field: the length CRC catches it.
  bytes[bytes.size() - 6] ^= 0x01;
  bytes[0] ^= 0x01;
  std::ofstream(corrupt, std::ios::binary | std::ios::trunc) << bytes;
  EXPECT_THROW(read_tfevents(corrupt), std::runtime_error);
}

}  // namespace
}  // namespace hrssm::train
