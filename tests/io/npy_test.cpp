#include "io/npy.h"

#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>

#include "common/error.h"

namespace hrssm::io {
namespace {

std::string temp_path(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / "hrssm_npy_test";
  std::filesystem::create_directories(dir);
  return (dir / name).string();
}

TEST(Npy, HeaderMatchesNumpyLayout) {
  const std::string h = npy_header(NpyDtype::F4, {2, 3});
  // numpy.save of a (2, 3) float32 array writes exactly this 128-byte header.
  ASSERT_EQ(h.size(), 128u);
  EXPECT_EQ(std::memcmp(h.data(), "\x93NUMPY\x01\x00", 8), 0);
  EXPECT_EQ(static_cast<uint8_t>(h[8]) | (static_cast<uint8_t>(h[9]) << 8), 118);
  const std::string dict = h.substr(10);
  EXPECT_EQ(dict.rfind("{'descr': '<f4', 'fortran_order': False, 'shape': (2, 3), }", 0), 0u);
  EXPECT_EQ(dict.back(), '\n');
  EXPECT_EQ(dict.find_first_not_of(' ', 59), dict.size() - 1);  // only spaces then '\n'
}

TEST(Npy, ShapeTuplesForZeroAndOneDimensions) {
  EXPECT_NE(npy_header(NpyDtype::I8, {5}).find("'shape': (5,), }"), std::string::npos);
  EXPECT_NE(npy_header(NpyDtype::F8, {}).find("'shape': (), }"), std::string::npos);
  for (auto d : {NpyDtype::F4, NpyDtype::F8, NpyDtype::U1, NpyDtype::I4, NpyDtype::I8, NpyDtype::B1})
    EXPECT_EQ(npy_header(d, {7, 1, 300000}).size() % 64, 0u);
}

TEST(Npy, DescrAndItemsize) {
  EXPECT_STREQ(npy_descr(NpyDtype::F4), "<f4");
  EXPECT_STREQ(npy_descr(NpyDtype::F8), "<f8");
  EXPECT_STREQ(npy_descr(NpyDtype::U1), "|u1");
  EXPECT_STREQ(npy_descr(NpyDtype::I4), "<i4");
  EXPECT_STREQ(npy_descr(NpyDtype::I8), "<i8");
  EXPECT_STREQ(npy_descr(NpyDtype::B1), "|b1");
  EXPECT_EQ(npy_itemsize(NpyDtype::F8), 8u);
  EXPECT_EQ(npy_itemsize(NpyDtype::B1), 1u);
}

TEST(Npy, WriteThenReadBackFloat) {
  const float values[6] = {0.f, 1.5f, -2.f, 3.25f, 1e-7f, -0.f};
  const std::string path = temp_path("f4.npy");
  write_npy(path, NpyDtype::F4, {2, 3}, values);
  EXPECT_EQ(std::filesystem::file_size(path), 128u + sizeof(values));
  const NpyArray a = read_npy(path);
  EXPECT_EQ(a.descr, "<f4");
  EXPECT_FALSE(a.fortran_order);
  EXPECT_EQ(a.shape, (std::vector<int64_t>{2, 3}));
  ASSERT_EQ(a.bytes.size(), sizeof(values));
  EXPECT_EQ(std::memcmp(a.bytes.data(), values, sizeof(values)), 0);
  // Little-endian layout of 1.5f = 0x3FC00000.
  EXPECT_EQ(a.bytes[4], 0x00);
  EXPECT_EQ(a.bytes[6], 0xC0);
  EXPECT_EQ(a.bytes[7], 0x3F);
}

TEST(Npy, WriteThenReadBackInt64AndBool) {
  const int64_t ints[3] = {-1, 0, 1LL << 40};
  write_npy(temp_path("i8.npy"), NpyDtype::I8, {3}, ints);
  NpyArray a = read_npy(temp_path("i8.npy"));
  EXPECT_EQ(a.descr, "<i8");
  EXPECT_EQ(a.shape, (std::vector<int64_t>{3}));
  ASSERT_EQ(a.bytes.size(), sizeof(ints));
  EXPECT_EQ(std::memcmp(a.bytes.data(), ints, sizeof(ints)), 0);

  const uint8_t flags[4] = {1, 0, 0, 1};
  write_npy(temp_path("b1.npy"), NpyDtype::B1, {2, 2}, flags);
  a = read_npy(temp_path("b1.npy"));
  EXPECT_EQ(a.descr, "|b1");
  EXPECT_EQ(a.bytes, (std::vector<uint8_t>{1, 0, 0, 1}));
}

TEST(Npy, EmptyArrayHasHeaderOnly) {
  write_npy(temp_path("empty.npy"), NpyDtype::U1, {0, 4}, nullptr);
  const NpyArray a = read_npy(temp_path("empty.npy"));
  EXPECT_EQ(a.shape, (std::vector<int64_t>{0, 4}));
  EXPECT_TRUE(a.bytes.empty());
}

TEST(Npy, UnwritablePathIsAUsageErrorNamingIt) {
  const float x = 1.f;
  try {
    write_npy("/nonexistent_dir_hrssm/x.npy", NpyDtype::F4, {1}, &x);
    FAIL() << "expected UsageError";
  } catch (const UsageError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent_dir_hrssm/x.npy"), std::string::npos);
  }
  EXPECT_THROW(write_npy(temp_path("neg.npy"), NpyDtype::F4, {-1}, &x), UsageError);
}

// Minimised crashers of fuzz/fuzz_npy (fuzz/regressions/npy): a header whose shape item is not a
// number made std::stoll throw std::invalid_argument, and a key without a value made
// std::string::compare throw std::out_of_range, instead of a UsageError naming the file.
std::string npy_with_header(const std::string& dict) {
  std::string bytes("\x93NUMPY\x01\x00", 8);
  bytes += static_cast<char>(dict.size() & 0xff);
  bytes += static_cast<char>(dict.size() >> 8);
  return bytes + dict;
}

void expect_bad_header(const std::string& dict, const std::string& message) {
  const std::string path = temp_path("bad_header.npy");
  std::ofstream(path, std::ios::binary | std::ios::trunc) << npy_with_header(dict);
  try {
    read_npy(path);
    FAIL() << "expected UsageError for " << dict;
  } catch (const UsageError& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(message), std::string::npos) << e.what();
  }
}

TEST(Npy, FuzzFoundMalformedHeadersAreUsageErrorsNamingTheFile) {
  expect_bad_header("{'descr': '<f4', 'fortran_order': False, 'shape': (x,), }", "shape item 'x' is not a dimension");
  expect_bad_header("{'descr': '<f4', 'shape': (2,), 'fortran_order':", "fortran_order has no value");
  expect_bad_header("{'descr': '<f4', 'fortran_order': False, 'shape': (-3,), }", "'-3' is not a dimension");
  expect_bad_header("{'descr': '<f4', 'fortran_order': False, 'shape': 7, }", "shape is not a tuple");
  expect_bad_header("{'descr': <f4, 'fortran_order': False, 'shape': (1,), }", "descr is not a quoted string");
  expect_bad_header("{'descr': '<f4', 'fortran_order': False, 'shape': (99999999999999999999,), }", "not a dimension");
}

}  // namespace
}  // namespace hrssm::io
