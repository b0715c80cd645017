// A GIF89a reader for tests, written from the format's description and independent of
// src/io/gif.cpp: global palette, loop and graphic-control extensions, LZW-coded frames.
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace hrssm::testing {

struct DecodedGif {
  int width = 0, height = 0;
  int loop_count = -1;  // -1: no NETSCAPE2.0 extension
  std::vector<int> delays;
  std::vector<std::vector<uint8_t>> frames;  // RGB
};

class ByteReader {
 public:
  explicit ByteReader(const std::string& s) : s_(s) {}
  uint8_t u8() {
    if (pos_ >= s_.size()) throw std::runtime_error("gif: truncated");
    return static_cast<uint8_t>(s_[pos_++]);
  }
  int u16() {
    const int lo = u8();
    return lo | (u8() << 8);
  }
  std::string bytes(size_t n) {
    std::string out;
    for (size_t i = 0; i < n; ++i) out += static_cast<char>(u8());
    return out;
  }
  std::string sub_blocks() {
    std::string out;
    for (int n = u8(); n != 0; n = u8()) out += bytes(n);
    return out;
  }

 private:
  const std::string& s_;
  size_t pos_ = 0;
};

inline std::vector<uint8_t> lzw_decode(const std::string& data, int min_code_size, size_t pixels) {
  const int clear = 1 << min_code_size, end = clear + 1;
  std::vector<std::vector<uint8_t>> table;
  auto reset = [&] {
    table.assign(clear + 2, {});
    for (int i = 0; i < clear; ++i) table[i] = {static_cast<uint8_t>(i)};
  };
  reset();
  int width = min_code_size + 1, prev = -1;
  size_t bit = 0;
  std::vector<uint8_t> out;
  while (true) {
    if (bit + width > data.size() * 8) throw std::runtime_error("gif: LZW stream ends without an end code");
    int code = 0;
    for (int k = 0; k < width; ++k, ++bit) code |= ((static_cast<uint8_t>(data[bit / 8]) >> (bit % 8)) & 1) << k;
    if (code == clear) {
      reset();
      width = min_code_size + 1;
      prev = -1;
      continue;
    }
    if (code == end) break;
    if (prev < 0) {
      out.insert(out.end(), table.at(code).begin(), table.at(code).end());
      prev = code;
      continue;
    }
    std::vector<uint8_t> entry;
    if (code < static_cast<int>(table.size())) {
      entry = table[code];
      std::vector<uint8_t> added = table[prev];
      added.push_back(entry[0]);
      table.push_back(added);
    } else if (code == static_cast<int>(table.size())) {
      entry = table[prev];
      entry.push_back(table[prev][0]);
      table.push_back(entry);
    } else {
      throw std::runtime_error("gif: code beyond the table");
    }
    out.insert(out.end(), entry.begin(), entry.end());
    if (static_cast<int>(table.size()) == (1 << width) && width < 12) ++width;
    prev = code;
  }
  if (out.size() != pixels) throw std::runtime_error("gif: frame has " + std::to_string(out.size()) + " pixels");
  return out;
}

inline DecodedGif decode_gif(const std::string& bytes) {
  ByteReader r(bytes);
  if (r.bytes(6) != "GIF89a") throw std::runtime_error("gif: bad signature");
  DecodedGif gif;
  gif.width = r.u16();
  gif.height = r.u16();
  const uint8_t packed = r.u8();
  r.u8();  // background
  r.u8();  // aspect
  if (!(packed & 0x80)) throw std::runtime_error("gif: no global palette");
  const std::string palette = r.bytes(3 * (size_t(2) << (packed & 7)));
  int delay = 0;
  for (uint8_t block = r.u8(); block != 0x3b; block = r.u8()) {
    if (block == 0x21) {
      const uint8_t label = r.u8();
      const std::string body = r.sub_blocks();
      if (label == 0xff && body.substr(0, 11) == "NETSCAPE2.0")
        gif.loop_count = static_cast<uint8_t>(body[12]) | (static_cast<uint8_t>(body[13]) << 8);
      if (label == 0xf9) delay = static_cast<uint8_t>(body[1]) | (static_cast<uint8_t>(body[2]) << 8);
    } else if (block == 0x2c) {
      r.u16(), r.u16();
      const int w = r.u16(), h = r.u16();
      if (r.u8() & 0x80) throw std::runtime_error("gif: unexpected local palette");
      const int min_code_size = r.u8();
      const auto indices = lzw_decode(r.sub_blocks(), min_code_size, size_t(w) * h);
      std::vector<uint8_t> rgb;
      for (uint8_t i : indices) rgb.insert(rgb.end(), palette.begin() + 3 * i, palette.begin() + 3 * i + 3);
      gif.frames.push_back(rgb);
      gif.delays.push_back(delay);
    } else {
      throw std::runtime_error("gif: unknown block");
    }
  }
  return gif;
}

}  // namespace hrssm::testing
