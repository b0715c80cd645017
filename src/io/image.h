// 8-bit images in memory and as PNG files (io layer).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace hrssm::io {

// Interleaved 8-bit pixels, HWC order, row 0 = top. channels: 1 (grey), 3 (RGB) or 4 (RGBA).
struct Image {
  int width = 0;
  int height = 0;
  int channels = 0;
  std::vector<uint8_t> data;

  Image() = default;
  Image(int w, int h, int c) : width(w), height(h), channels(c), data(size_t(w) * h * c) {}
  bool empty() const { return data.empty(); }
  uint8_t* pixel(int x, int y) { return data.data() + (size_t(y) * width + x) * channels; }
  const uint8_t* pixel(int x, int y) const {
    return data.data() + (size_t(y) * width + x) * channels;
  }
};

// The most pixels a decoded image or video frame may have (8192 x 8192): far more than any
// observation or distraction source needs, and a refusal instead of a multi-GB allocation when a
// 68-byte file's header claims 100000 x 100000.
inline constexpr int64_t kMaxImagePixels = int64_t{1} << 26;

// Writes an 8-bit PNG (grey, RGB or RGBA by channel count). Throws UsageError naming the path.
void write_png(const std::string& path, const Image& img);
// Reads a PNG as 8-bit: grey files give 1 channel, colour files 3, files with alpha 2 or 4.
// Throws UsageError naming the path (missing, unreadable, not a PNG, over kMaxImagePixels).
Image read_png(const std::string& path);

// How resize_bilinear turns the interpolated value back into a byte.
enum class Rounding {
  Nearest,   // round half up: OpenCV INTER_LINEAR on uint8 (OpenCV's fixed point differs by <= 1)
  Truncate,  // floor: torch bilinear on [0,1] floats, then *255 and a cast to uint8
};

// Bilinear resize with half-pixel centres (align_corners=false) and no antialiasing: the source
// coordinate of destination pixel x is (x + 0.5) * src_w / w - 0.5, clamped at 0, and the upper
// neighbour is clamped at the last pixel. Same sampling as OpenCV INTER_LINEAR and torch
// interpolate(mode="bilinear", align_corners=False, antialias=False). Returns src itself (a
// copy) when the size is unchanged.
Image resize_bilinear(const Image& src, int width, int height, Rounding rounding = Rounding::Nearest);

// ITU-R BT.601 luma, Y = 0.299 R + 0.587 G + 0.114 B rounded to nearest (what ffmpeg's rgb24 ->
// gray conversion gives on full-range input). 3- or 4-channel input; 1-channel input is copied.
Image to_grayscale(const Image& src);

// Grey -> RGB by repeating the value in all three channels (RGB input is copied).
Image gray_to_rgb(const Image& src);

}  // namespace hrssm::io
