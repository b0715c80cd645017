#include "train/tfevents.h"

#include <unistd.h>

#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <stdexcept>

#include "common/error.h"
#include "common/crc32c.h"

namespace hrssm::train {
namespace {

// ---- protobuf wire format: varints, fixed 32/64-bit, length-delimited ----
enum WireType { kVarint = 0, kFixed64 = 1, kLengthDelimited = 2, kFixed32 = 5 };

void put_varint(std::string& out, uint64_t v) {
  while (v >= 0x80) {
    out += static_cast<char>((v & 0x7f) | 0x80);
    v >>= 7;
  }
  out += static_cast<char>(v);
}

void put_tag(std::string& out, int field, WireType type) { put_varint(out, (uint64_t(field) << 3) | type); }

template <typename T>
void put_fixed(std::string& out, T value) {
  char bytes[sizeof(T)];
  std::memcpy(bytes, &value, sizeof(T));  // little-endian host (x86-64, aarch64)
  out.append(bytes, sizeof(T));
}

void put_bytes(std::string& out, int field, const std::string& bytes) {
  put_tag(out, field, kLengthDelimited);
  put_varint(out, bytes.size());
  out += bytes;
}

struct Reader {
  const std::string& s;
  size_t pos = 0;
  bool done() const { return pos >= s.size(); }
  uint64_t varint() {
    uint64_t v = 0;
    for (int shift = 0; shift < 64; shift += 7) {
      if (pos >= s.size()) throw std::runtime_error("tfevents: truncated varint");
      const uint8_t b = static_cast<uint8_t>(s[pos++]);
      v |= uint64_t(b & 0x7f) << shift;
      if (!(b & 0x80)) return v;
    }
    throw std::runtime_error("tfevents: varint too long");
  }
  std::string take(size_t n) {
    if (pos + n > s.size()) throw std::runtime_error("tfevents: truncated field");
    std::string out = s.substr(pos, n);
    pos += n;
    return out;
  }
  template <typename T>
  T fixed() {
    T v;
    const std::string b = take(sizeof(T));
    std::memcpy(&v, b.data(), sizeof(T));
    return v;
  }
  void skip(WireType type) {
    switch (type) {
      case kVarint: varint(); break;
      case kFixed64: take(8); break;
      case kLengthDelimited: take(varint()); break;
      case kFixed32: take(4); break;
      default: throw std::runtime_error("tfevents: unsupported wire type");
    }
  }
};

std::pair<std::string, float> decode_value(const std::string& bytes) {
  Reader r{bytes};
  std::pair<std::string, float> out{"", 0.f};
  while (!r.done()) {
    const uint64_t key = r.varint();
    const int field = static_cast<int>(key >> 3);
    const auto type = static_cast<WireType>(key & 7);
    if (field == 1 && type == kLengthDelimited) out.first = r.take(r.varint());
    else if (field == 2 && type == kFixed32) out.second = r.fixed<float>();
    else r.skip(type);
  }
  return out;
}

std::string hostname() {
  char name[256] = {};
  if (gethostname(name, sizeof name - 1) != 0 || name[0] == '\0') return "localhost";
  return name;
}

double now_seconds() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

}  // namespace

std::string encode_event(const TfEvent& event) {
  std::string out;
  put_tag(out, 1, kFixed64);
  put_fixed<double>(out, event.wall_time);
  put_tag(out, 2, kVarint);
  put_varint(out, static_cast<uint64_t>(event.step));
  if (!event.file_version.empty()) put_bytes(out, 3, event.file_version);
  if (!event.scalars.empty()) {
    std::string summary;
    for (const auto& [tag, value] : event.scalars) {
      std::string v;
      put_bytes(v, 1, tag);
      put_tag(v, 2, kFixed32);
      put_fixed<float>(v, value);
      put_bytes(summary, 1, v);
    }
    put_bytes(out, 5, summary);
  }
  return out;
}

TfEvent decode_event(const std::string& bytes) {
  Reader r{bytes};
  TfEvent event;
  while (!r.done()) {
    const uint64_t key = r.varint();
    const int field = static_cast<int>(key >> 3);
    const auto type = static_cast<WireType>(key & 7);
    if (field == 1 && type == kFixed64) {
      event.wall_time = r.fixed<double>();
    } else if (field == 2 && type == kVarint) {
      event.step = static_cast<int64_t>(r.varint());
    } else if (field == 3 && type == kLengthDelimited) {
      event.file_version = r.take(r.varint());
    } else if (field == 5 && type == kLengthDelimited) {
      const std::string summary = r.take(r.varint());
      Reader s{summary};
      while (!s.done()) {
        const uint64_t k = s.varint();
        if ((k >> 3) == 1 && (k & 7) == kLengthDelimited) event.scalars.push_back(decode_value(s.take(s.varint())));
        else s.skip(static_cast<WireType>(k & 7));
      }
    } else {
      r.skip(type);
    }
  }
  return event;
}

TfEventWriter::TfEventWriter(const std::string& dir) {
  std::filesystem::create_directories(dir);
  const auto seconds = static_cast<long long>(now_seconds());
  path_ = (std::filesystem::path(dir) / ("events.out.tfevents." + std::to_string(seconds) + "." + hostname())).string();
  file_ = std::fopen(path_.c_str(), "ab");
  if (!file_) throw UsageError("cannot create TensorBoard event file '" + path_ + "'");
  TfEvent version;
  version.wall_time = now_seconds();
  version.file_version = "brain.Event:2";
  write_record(encode_event(version));
  flush();
}

TfEventWriter::~TfEventWriter() {
  if (file_) std::fclose(file_);
}

void TfEventWriter::write_record(const std::string& data) {
  std::string header;
  put_fixed<uint64_t>(header, data.size());
  put_fixed<uint32_t>(header, masked_crc32c(header.data(), 8));
  std::string footer;
  put_fixed<uint32_t>(footer, masked_crc32c(data.data(), data.size()));
  const std::string record = header + data + footer;
  if (std::fwrite(record.data(), 1, record.size(), file_) != record.size())
    throw UsageError("cannot write TensorBoard event file '" + path_ + "'");
}

void TfEventWriter::write_scalars(int64_t step, const std::vector<std::pair<std::string, float>>& scalars) {
  TfEvent event;
  event.wall_time = now_seconds();
  event.step = step;
  event.scalars = scalars;
  write_record(encode_event(event));
}

void TfEventWriter::flush() { std::fflush(file_); }

std::vector<TfEvent> read_tfevents(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw UsageError("cannot read event file '" + path + "'");
  const std::string all((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::vector<TfEvent> events;
  size_t pos = 0;
  while (pos < all.size()) {
    if (pos + 12 > all.size()) throw std::runtime_error("tfevents: truncated record header");
    uint64_t length;
    uint32_t length_crc, data_crc;
    std::memcpy(&length, all.data() + pos, 8);
    std::memcpy(&length_crc, all.data() + pos + 8, 4);
    if (length_crc != masked_crc32c(all.data() + pos, 8)) throw std::runtime_error("tfevents: bad length CRC");
    if (pos + 12 + length + 4 > all.size()) throw std::runtime_error("tfevents: truncated record");
    const std::string data = all.substr(pos + 12, length);
    std::memcpy(&data_crc, all.data() + pos + 12 + length, 4);
    if (data_crc != masked_crc32c(data.data(), data.size())) throw std::runtime_error("tfevents: bad data CRC");
    events.push_back(decode_event(data));
    pos += 12 + length + 4;
  }
  return events;
}

}  // namespace hrssm::train
