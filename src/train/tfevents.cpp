#include "train/tfevents.h"

#include <unistd.h>

#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <optional>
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
};

// A protobuf message's fields, one at a time.
struct Field {
  int number = 0;
  WireType type = kVarint;
  uint64_t varint = 0;
  std::string bytes;  // length-delimited and fixed fields
};

template <typename F>
void for_each_field(const std::string& message, F&& f) {
  Reader r{message};
  while (!r.done()) {
    const uint64_t key = r.varint();
    Field field;
    field.number = static_cast<int>(key >> 3);
    field.type = static_cast<WireType>(key & 7);
    switch (field.type) {
      case kVarint: field.varint = r.varint(); break;
      case kFixed64: field.bytes = r.take(8); break;
      case kLengthDelimited: field.bytes = r.take(r.varint()); break;
      case kFixed32: field.bytes = r.take(4); break;
      default: throw std::runtime_error("tfevents: unsupported wire type");
    }
    f(field);
  }
}

template <typename T>
T fixed_of(const std::string& bytes) {
  T v;
  std::memcpy(&v, bytes.data(), sizeof(T));
  return v;
}

TfImage decode_image(const std::string& bytes) {
  TfImage image;
  for_each_field(bytes, [&](const Field& f) {
    if (f.number == 1 && f.type == kVarint) image.height = static_cast<int>(f.varint);
    if (f.number == 2 && f.type == kVarint) image.width = static_cast<int>(f.varint);
    if (f.number == 3 && f.type == kVarint) image.colorspace = static_cast<int>(f.varint);
    if (f.number == 4 && f.type == kLengthDelimited) image.encoded = f.bytes;
  });
  return image;
}

void decode_tensor(const std::string& bytes, TfTensor& tensor) {
  for_each_field(bytes, [&](const Field& f) {
    if (f.number == 1 && f.type == kVarint) tensor.dtype = static_cast<int>(f.varint);
    if (f.number == 8 && f.type == kLengthDelimited) tensor.string_val.push_back(f.bytes);
    if (f.number == 5 && f.type == kFixed32) tensor.float_val.push_back(fixed_of<float>(f.bytes));
    if (f.number == 5 && f.type == kLengthDelimited)  // packed
      for (size_t i = 0; i + 4 <= f.bytes.size(); i += 4) tensor.float_val.push_back(fixed_of<float>(f.bytes.substr(i, 4)));
  });
}

void decode_metadata(const std::string& bytes, TfTensor& tensor) {
  for_each_field(bytes, [&](const Field& f) {
    if (f.number != 1 || f.type != kLengthDelimited) return;
    for_each_field(f.bytes, [&](const Field& p) {
      if (p.number == 1 && p.type == kLengthDelimited) tensor.plugin_name = p.bytes;
      if (p.number == 2 && p.type == kLengthDelimited) tensor.plugin_content = p.bytes;
    });
  });
}

// One Summary.Value into the event's scalars, images or tensors.
void decode_value(const std::string& bytes, TfEvent& event) {
  std::string tag;
  std::optional<float> scalar;
  std::optional<TfImage> image;
  std::optional<TfTensor> tensor;
  std::string metadata;
  for_each_field(bytes, [&](const Field& f) {
    if (f.number == 1 && f.type == kLengthDelimited) tag = f.bytes;
    if (f.number == 2 && f.type == kFixed32) scalar = fixed_of<float>(f.bytes);
    if (f.number == 4 && f.type == kLengthDelimited) image = decode_image(f.bytes);
    if (f.number == 8 && f.type == kLengthDelimited) decode_tensor(f.bytes, tensor.emplace());
    if (f.number == 9 && f.type == kLengthDelimited) metadata = f.bytes;
  });
  if (image) {
    image->tag = tag;
    event.images.push_back(*image);
  } else if (tensor) {
    tensor->tag = tag;
    decode_metadata(metadata, *tensor);
    event.tensors.push_back(*tensor);
  } else {
    event.scalars.emplace_back(tag, scalar.value_or(0.f));
  }
}

// ---- encoding of the media values ----
std::string plugin_metadata(const std::string& plugin_name, const std::string& content) {
  std::string plugin;
  put_bytes(plugin, 1, plugin_name);
  if (!content.empty()) put_bytes(plugin, 2, content);
  std::string metadata;
  put_bytes(metadata, 1, plugin);
  return metadata;
}

std::string encode_tensor(const TfTensor& t) {
  std::string out;
  put_tag(out, 1, kVarint);
  put_varint(out, static_cast<uint64_t>(t.dtype));
  put_bytes(out, 2, "");  // a rank-0 shape
  for (float v : t.float_val) {
    put_tag(out, 5, kFixed32);
    put_fixed<float>(out, v);
  }
  for (const auto& s : t.string_val) put_bytes(out, 8, s);
  return out;
}

std::string encode_image(const TfImage& image) {
  std::string out;
  put_tag(out, 1, kVarint);
  put_varint(out, static_cast<uint64_t>(image.height));
  put_tag(out, 2, kVarint);
  put_varint(out, static_cast<uint64_t>(image.width));
  put_tag(out, 3, kVarint);
  put_varint(out, static_cast<uint64_t>(image.colorspace));
  put_bytes(out, 4, image.encoded);
  return out;
}

// google.protobuf.Value { double number_value = 2; string string_value = 3; bool bool_value = 4; }
std::string encode_protobuf_value(const HParamValue& v) {
  std::string out;
  switch (v.kind) {
    case HParamValue::kNumber:
      put_tag(out, 2, kFixed64);
      put_fixed<double>(out, v.number);
      break;
    case HParamValue::kString: put_bytes(out, 3, v.text); break;
    case HParamValue::kBool:
      put_tag(out, 4, kVarint);
      put_varint(out, v.flag ? 1 : 0);
      break;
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

// An event stamped now, at `step`.
TfEvent event_at(int64_t step) {
  TfEvent event;
  event.wall_time = now_seconds();
  event.step = step;
  return event;
}

}  // namespace

std::string encode_event(const TfEvent& event) {
  std::string out;
  put_tag(out, 1, kFixed64);
  put_fixed<double>(out, event.wall_time);
  put_tag(out, 2, kVarint);
  put_varint(out, static_cast<uint64_t>(event.step));
  if (!event.file_version.empty()) put_bytes(out, 3, event.file_version);
  std::string summary;
  for (const auto& [tag, value] : event.scalars) {
    std::string v;
    put_bytes(v, 1, tag);
    put_tag(v, 2, kFixed32);
    put_fixed<float>(v, value);
    put_bytes(summary, 1, v);
  }
  for (const auto& image : event.images) {
    std::string v;
    put_bytes(v, 1, image.tag);
    put_bytes(v, 4, encode_image(image));
    put_bytes(summary, 1, v);
  }
  for (const auto& tensor : event.tensors) {
    std::string v;
    put_bytes(v, 1, tensor.tag);
    put_bytes(v, 8, encode_tensor(tensor));
    put_bytes(v, 9, plugin_metadata(tensor.plugin_name, tensor.plugin_content));
    put_bytes(summary, 1, v);
  }
  if (!summary.empty()) put_bytes(out, 5, summary);
  return out;
}

TfEvent decode_event(const std::string& bytes) {
  TfEvent event;
  for_each_field(bytes, [&](const Field& f) {
    if (f.number == 1 && f.type == kFixed64) event.wall_time = fixed_of<double>(f.bytes);
    if (f.number == 2 && f.type == kVarint) event.step = static_cast<int64_t>(f.varint);
    if (f.number == 3 && f.type == kLengthDelimited) event.file_version = f.bytes;
    if (f.number == 5 && f.type == kLengthDelimited)
      for_each_field(f.bytes, [&](const Field& v) {
        if (v.number == 1 && v.type == kLengthDelimited) decode_value(v.bytes, event);
      });
  });
  return event;
}

std::string hparams_session_start(const std::vector<std::pair<std::string, HParamValue>>& hparams,
                                  double start_time_seconds) {
  std::string info;  // SessionStartInfo { map<string, Value> hparams = 1; double start_time_secs = 5; }
  for (const auto& [name, value] : hparams) {
    std::string entry;
    put_bytes(entry, 1, name);
    put_bytes(entry, 2, encode_protobuf_value(value));
    put_bytes(info, 1, entry);
  }
  put_tag(info, 5, kFixed64);
  put_fixed<double>(info, start_time_seconds);
  std::string data;  // HParamsPluginData { int32 version = 1 (0: omitted); session_start_info = 3; }
  put_bytes(data, 3, info);
  return data;
}

TfEventWriter::TfEventWriter(const std::string& dir) {
  std::filesystem::create_directories(dir);
  const auto seconds = static_cast<long long>(now_seconds());
  path_ = (std::filesystem::path(dir) / ("events.out.tfevents." + std::to_string(seconds) + "." + hostname())).string();
  file_ = std::fopen(path_.c_str(), "ab");
  if (!file_) throw UsageError("cannot create TensorBoard event file '" + path_ + "'");
  TfEvent version = event_at(0);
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
  TfEvent event = event_at(step);
  event.scalars = scalars;
  write_record(encode_event(event));
}

void TfEventWriter::write_image(int64_t step, const TfImage& image) {
  TfEvent event = event_at(step);
  event.images.push_back(image);
  write_record(encode_event(event));
}

void TfEventWriter::write_text(int64_t step, const std::string& tag, const std::string& markdown) {
  TfEvent event = event_at(step);
  TfTensor text;
  text.tag = tag;
  text.plugin_name = "text";  // TextPluginData { version = 0 }: no content bytes
  text.dtype = 7;             // DT_STRING
  text.string_val.push_back(markdown);
  event.tensors.push_back(text);
  write_record(encode_event(event));
}

void TfEventWriter::write_hparams(const std::vector<std::pair<std::string, HParamValue>>& hparams) {
  TfEvent event = event_at(0);
  TfTensor start;
  start.tag = kHParamsSessionStartTag;
  start.plugin_name = "hparams";
  start.plugin_content = hparams_session_start(hparams, event.wall_time);
  start.dtype = 1;  // DT_FLOAT: the plugin's summaries carry a placeholder scalar 0
  start.float_val.push_back(0.f);
  event.tensors.push_back(start);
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
