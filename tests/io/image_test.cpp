#include <gtest/gtest.h>

#include <fstream>

#include "common/error.h"
#include "common/rng.h"
#include "io/image.h"
#include "support/scratch_files.h"

namespace hrssm::io {
namespace {

using test_support::ScratchDir;

Image random_image(int w, int h, int c, uint64_t seed) {
  Rng rng(seed);
  Image img(w, h, c);
  for (uint8_t& v : img.data) v = static_cast<uint8_t>(rng.randint(256));
  return img;
}

Image from_values(int w, int h, int c, std::vector<uint8_t> values) {
  Image img(w, h, c);
  img.data = std::move(values);
  return img;
}

TEST(Png, RoundTripsBitExactlyForEveryChannelCount) {
  ScratchDir dir;
  for (int c : {1, 3, 4}) {
    const Image img = random_image(37, 23, c, 100 + c);
    const std::string path = dir.file("img" + std::to_string(c) + ".png");
    write_png(path, img);
    const Image back = read_png(path);
    EXPECT_EQ(back.width, 37);
    EXPECT_EQ(back.height, 23);
    EXPECT_EQ(back.channels, c);
    EXPECT_EQ(back.data, img.data) << c << " channels";
  }
}

TEST(Png, ErrorsNameThePath) {
  ScratchDir dir;
  const std::string missing = dir.file("missing.png");
  try {
    read_png(missing);
    FAIL() << "no throw";
  } catch (const UsageError& e) {
    EXPECT_NE(std::string(e.what()).find(missing), std::string::npos);
  }
  EXPECT_THROW(read_png(dir.write_text("text.png", "not a png")), UsageError);
  EXPECT_THROW(write_png(dir.file("no/such/dir/x.png"), random_image(4, 4, 3, 1)), UsageError);
  EXPECT_THROW(write_png(dir.file("bad.png"), Image(4, 4, 5)), UsageError);
}

// Halving each axis samples at source x = 2i + 0.5: the mean of each 2x2 block.
// fuzz/regressions/png/ihdr_100000x100000: 68 bytes whose header claims 10^10 pixels made
// read_png allocate 30 GB (std::bad_alloc, or the OOM killer) before decoding anything. Found by
// hand while giving fuzz/fuzz_png valid chunk CRCs; the limit is checked before allocating.
TEST(Png, HugeHeaderIsRefusedBeforeAllocating) {
  ScratchDir dir;
  const std::string path = dir.file("huge.png");
  std::ofstream(path, std::ios::binary)
      << std::string("\x89PNG\r\n\x1a\n\x00\x00\x00\x0dIHDR\x00\x01\x86\xa0\x00\x01\x86\xa0\x08\x02\x00\x00\x00"
                     "\x27\x30\x9c\x9f\x00\x00\x00\x0bIDAT\x78\x9c\x63\x60\x80\x01\x00\x00\x0a\x00\x01\x7f\x80"
                     "\x74\x5e\x00\x00\x00\x00IEND\xae\x42\x60\x82",
                     68);
  try {
    read_png(path);
    FAIL() << "expected UsageError";
  } catch (const UsageError& e) {
    EXPECT_NE(std::string(e.what()).find(path + " is 100000x100000: more than"), std::string::npos) << e.what();
  }
}

TEST(ResizeBilinear, HalvingAveragesTwoByTwoBlocks) {
  const Image src = from_values(4, 4, 1, {0,  10, 20, 30,
                                          40, 50, 60, 70,
                                          1,  2,  200, 100,
                                          3,  4,  0,   0});
  const Image out = resize_bilinear(src, 2, 2);
  ASSERT_EQ(out.width, 2);
  ASSERT_EQ(out.height, 2);
  EXPECT_EQ(out.data, (std::vector<uint8_t>{25, 45, 3, 75}));  // 2.5 rounds up to 3
  const Image cut = resize_bilinear(src, 2, 2, Rounding::Truncate);
  EXPECT_EQ(cut.data, (std::vector<uint8_t>{25, 45, 2, 75}));
}

// 2 -> 4 samples at -0.25 (clamped to 0), 0.25, 0.75, 1.25 (upper neighbour clamped).
TEST(ResizeBilinear, DoublingUsesHalfPixelCentresAndClampsAtTheBorder) {
  const Image row = resize_bilinear(from_values(2, 1, 1, {0, 100}), 4, 1);
  EXPECT_EQ(row.data, (std::vector<uint8_t>{0, 25, 75, 100}));
  // 2-D: at (0.25, 0.25) the top pair gives 25, the bottom pair 200 + 0.25 * (40 - 200) = 160,
  // and 25 + 0.25 * (160 - 25) = 58.75.
  const Image grid = resize_bilinear(from_values(2, 2, 1, {0, 100, 200, 40}), 4, 4);
  EXPECT_EQ(grid.pixel(1, 1)[0], 59);
  EXPECT_EQ(grid.pixel(0, 0)[0], 0);
  EXPECT_EQ(grid.pixel(3, 3)[0], 40);
}

// 3 -> 2: scale 1.5, samples at 0.25 and 1.75: 0 + 0.25 * 30 = 7.5 and 30 + 0.75 * 60 = 75.
TEST(ResizeBilinear, NonIntegerScaleAndRoundingModes) {
  const Image src = from_values(3, 1, 1, {0, 30, 90});
  EXPECT_EQ(resize_bilinear(src, 2, 1).data, (std::vector<uint8_t>{8, 75}));
  EXPECT_EQ(resize_bilinear(src, 2, 1, Rounding::Truncate).data, (std::vector<uint8_t>{7, 75}));
}

TEST(ResizeBilinear, ChannelsAreIndependentAndSameSizeIsACopy) {
  const Image src = from_values(2, 1, 3, {0, 200, 10, 100, 0, 10});
  const Image out = resize_bilinear(src, 4, 1);
  EXPECT_EQ(out.channels, 3);
  EXPECT_EQ(out.data, (std::vector<uint8_t>{0, 200, 10, 25, 150, 10, 75, 50, 10, 100, 0, 10}));
  const Image same = random_image(5, 7, 3, 9);
  EXPECT_EQ(resize_bilinear(same, 5, 7).data, same.data);
  EXPECT_THROW(resize_bilinear(same, 0, 7), UsageError);
}

// BT.601: 0.299 R + 0.587 G + 0.114 B.
TEST(Grayscale, PureColoursGiveBt601Luma) {
  const Image rgb = from_values(6, 1, 3, {255, 0, 0,   0, 255, 0,   0, 0, 255,
                                          255, 255, 255,   0, 0, 0,   100, 150, 200});
  const Image g = to_grayscale(rgb);
  ASSERT_EQ(g.channels, 1);
  // 76.245, 149.685, 29.07, 255, 0, 29.9 + 88.05 + 22.8 = 140.75
  EXPECT_EQ(g.data, (std::vector<uint8_t>{76, 150, 29, 255, 0, 141}));
  const Image back = gray_to_rgb(g);
  EXPECT_EQ(back.channels, 3);
  EXPECT_EQ(back.pixel(1, 0)[0], 150);
  EXPECT_EQ(back.pixel(1, 0)[2], 150);
  EXPECT_THROW(to_grayscale(Image(2, 2, 2)), UsageError);
}

}  // namespace
}  // namespace hrssm::io
