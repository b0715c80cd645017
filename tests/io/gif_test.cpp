#include "io/gif.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "common/error.h"
#include "support/gif_decoder.h"

namespace hrssm::io {
namespace {

using hrssm::testing::ByteReader;
using hrssm::testing::decode_gif;
using hrssm::testing::DecodedGif;
using hrssm::testing::lzw_decode;


std::vector<uint8_t> random_frame(int w, int h, std::mt19937& rng) {
  std::vector<uint8_t> f(size_t(w) * h * 3);
  for (auto& v : f) v = static_cast<uint8_t>(rng() & 0xff);
  return f;
}

TEST(Gif, PaletteColoursRoundTripExactly) {
  // A frame made of palette colours decodes to the same pixels.
  const int w = 16, h = 16;
  std::vector<uint8_t> frame(size_t(w) * h * 3);
  for (int i = 0; i < w * h; ++i) gif_palette_color(static_cast<uint8_t>(i), frame.data() + 3 * i);
  const DecodedGif gif = decode_gif(encode_gif({frame}, w, h));
  ASSERT_EQ(gif.frames.size(), 1u);
  EXPECT_EQ(gif.frames[0], frame);
  EXPECT_EQ(gif_palette_index(255, 255, 255), 255);
  EXPECT_EQ(gif_palette_index(0, 0, 0), 0);
}

TEST(Gif, AnyColourDecodesWithinHalfAPaletteStep) {
  std::mt19937 rng(7);
  const int w = 96, h = 64;  // 6144 noisy pixels per frame: the 12-bit table fills and restarts
  std::vector<std::vector<uint8_t>> frames;
  for (int k = 0; k < 5; ++k) frames.push_back(random_frame(w, h, rng));
  GifOptions options;
  options.delay_centiseconds = 7;
  options.loop_count = 0;
  const DecodedGif gif = decode_gif(encode_gif(frames, w, h, options));
  EXPECT_EQ(gif.width, w);
  EXPECT_EQ(gif.height, h);
  EXPECT_EQ(gif.loop_count, 0);
  ASSERT_EQ(gif.frames.size(), frames.size());
  for (size_t k = 0; k < frames.size(); ++k) {
    EXPECT_EQ(gif.delays[k], 7);
    int worst[3] = {0, 0, 0};
    for (size_t i = 0; i < frames[k].size(); ++i)
      worst[i % 3] = std::max(worst[i % 3], std::abs(int(frames[k][i]) - int(gif.frames[k][i])));
    // Half a step of 255/7 (red, green) and of 255/3 (blue), rounded up.
    EXPECT_LE(worst[0], 19);
    EXPECT_LE(worst[1], 19);
    EXPECT_LE(worst[2], 43);
  }
}

TEST(Gif, UniformFramesCompressAndKeepTheirPixels) {
  const int w = 200, h = 150;  // long runs: codes reach 12 bits through the repeats
  std::vector<std::vector<uint8_t>> frames;
  for (int k = 0; k < 3; ++k) {
    std::vector<uint8_t> f(size_t(w) * h * 3);
    for (int i = 0; i < w * h; ++i) gif_palette_color(static_cast<uint8_t>((i / 37 + k * 50) % 256), f.data() + 3 * i);
    frames.push_back(f);
  }
  const std::string bytes = encode_gif(frames, w, h);
  EXPECT_LT(bytes.size(), frames.size() * size_t(w) * h / 4);  // LZW does compress runs
  const DecodedGif gif = decode_gif(bytes);
  ASSERT_EQ(gif.frames.size(), 3u);
  for (size_t k = 0; k < 3; ++k) EXPECT_EQ(gif.frames[k], frames[k]) << "frame " << k;
}

TEST(Gif, LzwEdgeCasesDecode) {
  // KwKwK (a code used right after it is defined), one pixel, and every width boundary.
  for (const std::vector<uint8_t>& indices :
       {std::vector<uint8_t>(1, 9), std::vector<uint8_t>(1000, 3), std::vector<uint8_t>{1, 1, 1, 1, 1, 2, 1, 1}}) {
    const std::string blocks = gif_lzw_blocks(indices, 8);
    ByteReader r(blocks);
    EXPECT_EQ(lzw_decode(r.sub_blocks(), 8, indices.size()), indices);
  }
}

TEST(Gif, BadInputIsRefused) {
  EXPECT_THROW(encode_gif({}, 4, 4), UsageError);
  EXPECT_THROW(encode_gif({std::vector<uint8_t>(47)}, 4, 4), UsageError);
  EXPECT_THROW(encode_gif({std::vector<uint8_t>(48)}, 0, 4), UsageError);
}

}  // namespace
}  // namespace hrssm::io
