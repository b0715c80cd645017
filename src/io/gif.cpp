#include "io/gif.h"

#include <unordered_map>

#include "common/error.h"

namespace hrssm::io {
namespace {

constexpr int kLzwMaxCodes = 4096;  // 12-bit codes

// Levels per channel of the fixed palette: 8 x 8 x 4 = 256 entries.
constexpr int kLevels[3] = {8, 8, 4};

uint8_t nearest_level(uint8_t value, int levels) {
  return static_cast<uint8_t>((value * (levels - 1) + 127) / 255);
}

uint8_t level_value(int level, int levels) { return static_cast<uint8_t>((level * 255 + (levels - 1) / 2) / (levels - 1)); }

void put_u16(std::string& out, int v) {
  out += static_cast<char>(v & 0xff);
  out += static_cast<char>((v >> 8) & 0xff);
}

// Codes packed least-significant bit first, as GIF's LZW stream is.
class BitPacker {
 public:
  void put(int code, int width) {
    bits_ |= static_cast<uint32_t>(code) << count_;
    count_ += width;
    while (count_ >= 8) {
      bytes_ += static_cast<char>(bits_ & 0xff);
      bits_ >>= 8;
      count_ -= 8;
    }
  }
  std::string finish() {
    if (count_ > 0) bytes_ += static_cast<char>(bits_ & 0xff);
    bits_ = 0;
    count_ = 0;
    return std::move(bytes_);
  }

 private:
  std::string bytes_;
  uint32_t bits_ = 0;
  int count_ = 0;
};

// Data split into sub-blocks of at most 255 bytes, each after its length, then the empty block.
std::string sub_blocks(const std::string& data) {
  std::string out;
  for (size_t pos = 0; pos < data.size(); pos += 255) {
    const size_t n = std::min<size_t>(255, data.size() - pos);
    out += static_cast<char>(n);
    out.append(data, pos, n);
  }
  out += '\0';
  return out;
}

std::string global_palette() {
  std::string out;
  for (int i = 0; i < 256; ++i) {
    uint8_t rgb[3];
    gif_palette_color(static_cast<uint8_t>(i), rgb);
    out.append(reinterpret_cast<const char*>(rgb), 3);
  }
  return out;
}

std::string loop_extension(int loop_count) {
  std::string out("\x21\xff\x0b" "NETSCAPE2.0" "\x03\x01", 16);
  put_u16(out, loop_count);
  out += '\0';
  return out;
}

std::string frame_block(const std::vector<uint8_t>& rgb, int width, int height, int delay) {
  std::string out("\x21\xf9\x04\x04", 4);  // graphic control: disposal 1 (leave the frame in place)
  put_u16(out, delay);
  out += std::string("\x00\x00", 2);  // no transparent colour; block end
  out += '\x2c';                      // image descriptor at (0, 0), no local palette
  put_u16(out, 0);
  put_u16(out, 0);
  put_u16(out, width);
  put_u16(out, height);
  out += '\0';
  std::vector<uint8_t> indices(static_cast<size_t>(width) * height);
  for (size_t i = 0; i < indices.size(); ++i)
    indices[i] = gif_palette_index(rgb[3 * i], rgb[3 * i + 1], rgb[3 * i + 2]);
  out += '\x08';  // minimum code size of 256 colours
  out += gif_lzw_blocks(indices, 8);
  return out;
}

}  // namespace

uint8_t gif_palette_index(uint8_t r, uint8_t g, uint8_t b) {
  return static_cast<uint8_t>((nearest_level(r, kLevels[0]) << 5) | (nearest_level(g, kLevels[1]) << 2) |
                              nearest_level(b, kLevels[2]));
}

void gif_palette_color(uint8_t index, uint8_t rgb[3]) {
  rgb[0] = level_value(index >> 5, kLevels[0]);
  rgb[1] = level_value((index >> 2) & 7, kLevels[1]);
  rgb[2] = level_value(index & 3, kLevels[2]);
}

std::string gif_lzw_blocks(const std::vector<uint8_t>& indices, int min_code_size) {
  const int clear = 1 << min_code_size;
  const int end = clear + 1;
  std::unordered_map<uint32_t, int> table;  // (prefix code << 8 | next index) -> code
  int width = min_code_size + 1;
  int next = end + 1;
  BitPacker bits;
  bits.put(clear, width);
  // The decoder adds an entry after every code but the first after a clear, one code behind
  // the encoder: widths grow when `next` passes the current width's range, as it sees them.
  auto grow = [&] {
    ++next;
    if (next > (1 << width) && width < 12) ++width;
  };
  int prefix = indices.empty() ? -1 : indices[0];
  for (size_t i = 1; i < indices.size(); ++i) {
    const uint32_t key = (static_cast<uint32_t>(prefix) << 8) | indices[i];
    const auto found = table.find(key);
    if (found != table.end()) {
      prefix = found->second;
      continue;
    }
    bits.put(prefix, width);
    table.emplace(key, next);
    grow();
    if (next == kLzwMaxCodes) {  // table full: start over
      bits.put(clear, width);
      table.clear();
      width = min_code_size + 1;
      next = end + 1;
    }
    prefix = indices[i];
  }
  if (prefix >= 0) {
    bits.put(prefix, width);
    grow();  // the decoder adds its entry for this code before reading the end code
  }
  bits.put(end, std::min(width, 12));
  return sub_blocks(bits.finish());
}

std::string encode_gif(const std::vector<std::vector<uint8_t>>& frames, int width, int height,
                       const GifOptions& options) {
  if (frames.empty()) throw UsageError("GIF: no frames to encode");
  if (width < 1 || height < 1 || width > 65535 || height > 65535)
    throw UsageError("GIF: frame size " + std::to_string(width) + "x" + std::to_string(height) + " is out of range");
  const size_t frame_bytes = static_cast<size_t>(width) * height * 3;
  std::string out = "GIF89a";
  put_u16(out, width);
  put_u16(out, height);
  out += std::string("\xf7\x00\x00", 3);  // global palette of 256 entries, 8 bits per channel
  out += global_palette();
  out += loop_extension(options.loop_count);
  for (const auto& frame : frames) {
    if (frame.size() != frame_bytes)
      throw UsageError("GIF: a frame has " + std::to_string(frame.size()) + " bytes, expected " +
                       std::to_string(frame_bytes));
    out += frame_block(frame, width, height, options.delay_centiseconds);
  }
  out += '\x3b';
  return out;
}

}  // namespace hrssm::io
