#include "io/image.h"

#include <png.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>

#include "common/atomic_file.h"
#include "common/error.h"

namespace hrssm::io {

namespace {

// PNG_FORMAT_GRAY is 0, so "no format" is -1.
long png_format_for(int channels) {
  switch (channels) {
    case 1: return PNG_FORMAT_GRAY;
    case 2: return PNG_FORMAT_GA;
    case 3: return PNG_FORMAT_RGB;
    case 4: return PNG_FORMAT_RGBA;
  }
  return -1;
}

// Keeps the file's own layout (no colour conversion), so 8-bit files read back bit-exactly.
int channels_of(const png_image& info) {
  const bool colour = info.format & PNG_FORMAT_FLAG_COLOR;
  const bool alpha = info.format & PNG_FORMAT_FLAG_ALPHA;
  return (colour ? 3 : 1) + (alpha ? 1 : 0);
}

// One axis of a bilinear resize: the two source indices and the weight of the upper one.
struct Tap {
  int lo, hi;
  double w;
};

std::vector<Tap> taps(int src, int dst) {
  std::vector<Tap> t(dst);
  const double scale = double(src) / dst;
  for (int i = 0; i < dst; ++i) {
    double s = (i + 0.5) * scale - 0.5;
    if (s < 0) s = 0;
    int lo = static_cast<int>(s);
    if (lo > src - 1) lo = src - 1;
    t[i] = {lo, lo < src - 1 ? lo + 1 : lo, s - lo};
  }
  return t;
}

uint8_t to_byte(double v, Rounding r) {
  // The epsilon absorbs double error on values that are exact integers in real arithmetic.
  const double q = r == Rounding::Nearest ? std::floor(v + 0.5) : std::floor(v + 1e-7);
  return static_cast<uint8_t>(q < 0 ? 0 : (q > 255 ? 255 : q));
}

}  // namespace

void write_png(const std::string& path, const Image& img) {
  const long format = png_format_for(img.channels);
  if (format < 0 || img.width <= 0 || img.height <= 0 ||
      img.data.size() != size_t(img.width) * img.height * img.channels) {
    throw UsageError("write_png " + path + ": invalid image " + std::to_string(img.width) + "x" +
                     std::to_string(img.height) + "x" + std::to_string(img.channels));
  }
  png_image info{};
  info.version = PNG_IMAGE_VERSION;
  info.width = img.width;
  info.height = img.height;
  info.format = static_cast<png_uint_32>(format);
  // Through a temporary, so that a killed run never leaves a torn PNG under the final name.
  const std::string temp = temp_path_for(path);
  if (!png_image_write_to_file(&info, temp.c_str(), 0, img.data.data(), 0, nullptr)) {
    const int err = errno;
    std::remove(temp.c_str());
    throw_write_error("cannot write PNG " + path + " (" + info.message + ")", err);
  }
  commit_temp_file(temp, path);
}

Image read_png(const std::string& path) {
  if (!std::filesystem::is_regular_file(path)) throw UsageError("PNG file not found: " + path);
  png_image info{};
  info.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_file(&info, path.c_str())) {
    throw UsageError("cannot read PNG " + path + ": " + info.message);
  }
  if (int64_t{info.width} * info.height > kMaxImagePixels) {
    png_image_free(&info);
    throw UsageError("PNG " + path + " is " + std::to_string(info.width) + "x" + std::to_string(info.height) +
                     ": more than the " + std::to_string(kMaxImagePixels) + " pixels an image may have");
  }
  const int channels = channels_of(info);
  info.format = static_cast<png_uint_32>(png_format_for(channels));
  Image img(info.width, info.height, channels);
  if (!png_image_finish_read(&info, nullptr, img.data.data(), 0, nullptr)) {
    const std::string why = info.message;
    png_image_free(&info);
    throw UsageError("cannot decode PNG " + path + ": " + why);
  }
  return img;
}

Image resize_bilinear(const Image& src, int width, int height, Rounding rounding) {
  if (width <= 0 || height <= 0 || src.width <= 0 || src.height <= 0) {
    throw UsageError("resize_bilinear: cannot resize " + std::to_string(src.width) + "x" +
                     std::to_string(src.height) + " to " + std::to_string(width) + "x" +
                     std::to_string(height));
  }
  if (width == src.width && height == src.height) return src;
  const std::vector<Tap> xs = taps(src.width, width), ys = taps(src.height, height);
  const int c = src.channels;
  Image out(width, height, c);
  uint8_t* dst = out.data.data();
  for (const Tap& ty : ys) {
    const uint8_t* r0 = src.pixel(0, ty.lo);
    const uint8_t* r1 = src.pixel(0, ty.hi);
    for (const Tap& tx : xs) {
      const uint8_t *a = r0 + tx.lo * c, *b = r0 + tx.hi * c;
      const uint8_t *p = r1 + tx.lo * c, *q = r1 + tx.hi * c;
      for (int k = 0; k < c; ++k) {
        const double top = a[k] + tx.w * (b[k] - a[k]);
        const double bottom = p[k] + tx.w * (q[k] - p[k]);
        *dst++ = to_byte(top + ty.w * (bottom - top), rounding);
      }
    }
  }
  return out;
}

Image to_grayscale(const Image& src) {
  if (src.channels == 1) return src;
  if (src.channels != 3 && src.channels != 4) {
    throw UsageError("to_grayscale: expected 1, 3 or 4 channels, got " +
                     std::to_string(src.channels));
  }
  Image out(src.width, src.height, 1);
  const size_t n = size_t(src.width) * src.height;
  const uint8_t* p = src.data.data();
  for (size_t i = 0; i < n; ++i, p += src.channels) {
    // Fixed point (weights * 2^16, summing to 65536) keeps the result independent of FP rounding.
    const uint32_t y = 19595u * p[0] + 38470u * p[1] + 7471u * p[2];
    out.data[i] = static_cast<uint8_t>((y + 32768u) >> 16);
  }
  return out;
}

Image gray_to_rgb(const Image& src) {
  if (src.channels == 3) return src;
  if (src.channels != 1) {
    throw UsageError("gray_to_rgb: expected 1 channel, got " + std::to_string(src.channels));
  }
  Image out(src.width, src.height, 3);
  for (size_t i = 0; i < src.data.size(); ++i) {
    out.data[3 * i] = out.data[3 * i + 1] = out.data[3 * i + 2] = src.data[i];
  }
  return out;
}

}  // namespace hrssm::io
