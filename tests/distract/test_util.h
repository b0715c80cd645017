// Helpers for the distraction tests: small synthetic media files (and the shared scratch folders).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "common/rng.h"
#include "io/image.h"
#include "io/video_writer.h"
#include "support/scratch_files.h"

namespace hrssm::distract::testing {

using test_support::ScratchDir;
using test_support::write_text;

// Frame t of a synthetic clip: a flat colour that depends on (seed, t) and a moving white square.
inline std::vector<uint8_t> synthetic_frame(int w, int h, int t, int seed) {
  std::vector<uint8_t> rgb(static_cast<size_t>(w) * h * 3);
  const uint8_t r = static_cast<uint8_t>(40 + 20 * seed), g = static_cast<uint8_t>(60 + 5 * t), b = 90;
  for (int i = 0; i < w * h; ++i) {
    rgb[3 * i] = r;
    rgb[3 * i + 1] = g;
    rgb[3 * i + 2] = b;
  }
  const int s = w / 4, x0 = (t * 3) % (w - s), y0 = h / 3;
  for (int y = y0; y < y0 + s; ++y)
    for (int x = x0; x < x0 + s; ++x)
      for (int c = 0; c < 3; ++c) rgb[3 * (y * w + x) + c] = 240;
  return rgb;
}

inline void write_video(const std::string& path, int w, int h, int frames, int seed) {
  io::VideoWriter writer(path, w, h, 25.0);
  for (int t = 0; t < frames; ++t) writer.write(synthetic_frame(w, h, t, seed).data());
  writer.close();
}

inline void write_png_image(const std::string& path, int w, int h, uint8_t r, uint8_t g, uint8_t b) {
  io::Image img(w, h, 3);
  for (int i = 0; i < w * h; ++i) {
    img.data[3 * i] = r;
    img.data[3 * i + 1] = g;
    img.data[3 * i + 2] = b;
  }
  io::write_png(path, img);
}

}  // namespace hrssm::distract::testing
