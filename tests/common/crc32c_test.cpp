// CRC-32C: the published check value, and the CPU-instruction path equal to the table version on
// random buffers of every length up to 300 bytes and every start offset modulo 8, and when chained.
#include <gtest/gtest.h>

#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "common/crc32c.h"

namespace hrssm {
namespace {

TEST(Crc32c, MatchesTheCheckValuesOfTheCastagnoliPolynomial) {
  const std::string digits = "123456789";
  EXPECT_EQ(crc32c(digits.data(), digits.size()), 0xE3069283u);  // the standard check value
  EXPECT_EQ(crc32c_table(digits.data(), digits.size()), 0xE3069283u);
  const std::vector<uint8_t> zeros(32, 0);
  EXPECT_EQ(crc32c(zeros.data(), zeros.size()), 0x8A9136AAu);  // RFC 3720 B.4: 32 bytes of zeros
  EXPECT_EQ(crc32c(nullptr, 0), 0u);
}

TEST(Crc32c, HardwarePathEqualsTheTableOnEveryLengthAndAlignment) {
#if defined(__x86_64__)
  EXPECT_EQ(crc32c_hardware(), static_cast<bool>(__builtin_cpu_supports("sse4.2")));
#endif
  std::mt19937 gen(7);
  std::vector<uint8_t> buffer(4096 + 16);
  for (uint8_t& b : buffer) b = static_cast<uint8_t>(gen());
  for (size_t offset = 0; offset < 8; ++offset)
    for (size_t length = 0; length <= 300; ++length)
      ASSERT_EQ(crc32c(buffer.data() + offset, length), crc32c_table(buffer.data() + offset, length))
          << "offset " << offset << " length " << length;
  EXPECT_EQ(crc32c(buffer.data() + 3, 4096), crc32c_table(buffer.data() + 3, 4096));
}

TEST(Crc32c, ChainedUpdatesEqualOneCallOverTheWhole) {
  std::mt19937 gen(11);
  std::vector<uint8_t> buffer(1000);
  for (uint8_t& b : buffer) b = static_cast<uint8_t>(gen());
  const uint32_t whole = crc32c_table(buffer.data(), buffer.size());
  for (size_t cut : {size_t{0}, size_t{1}, size_t{7}, size_t{513}, size_t{999}}) {
    EXPECT_EQ(crc32c(buffer.data() + cut, buffer.size() - cut, crc32c(buffer.data(), cut)), whole) << cut;
    EXPECT_EQ(crc32c_table(buffer.data() + cut, buffer.size() - cut, crc32c_table(buffer.data(), cut)), whole) << cut;
  }
}

}  // namespace
}  // namespace hrssm
