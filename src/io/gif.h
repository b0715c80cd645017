// Animated GIF89a files in memory (io layer, no dependency): what TensorBoard shows as a video in
// an image summary. One fixed 256-colour palette (3 bits red, 3 green, 2 blue), LZW-coded frames,
// a loop extension so the browser repeats the clip.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace hrssm::io {

// Palette index of an RGB colour: the nearest level of each channel (8 red, 8 green, 4 blue).
uint8_t gif_palette_index(uint8_t r, uint8_t g, uint8_t b);
// The RGB colour of palette entry `index` (levels spread over 0..255, both ends included).
void gif_palette_color(uint8_t index, uint8_t rgb[3]);

struct GifOptions {
  int delay_centiseconds = 4;  // per frame (GIF counts in 1/100 s; 4 = 25 fps)
  int loop_count = 0;          // 0 = forever
};

// GIF bytes of `frames` (each width x height x 3 RGB bytes, row 0 on top). UsageError when a
// frame has another size, there are no frames, or a side is outside 1..65535.
std::string encode_gif(const std::vector<std::vector<uint8_t>>& frames, int width, int height,
                       const GifOptions& options = {});

// The LZW code stream of one frame's palette indices with the given minimum code size, packed
// into GIF's sub-blocks (exposed for tests).
std::string gif_lzw_blocks(const std::vector<uint8_t>& indices, int min_code_size);

}  // namespace hrssm::io
