#include "io/npy.h"

#include <charconv>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <memory>

#include "common/error.h"

namespace hrssm::io {
namespace {

constexpr char kMagic[] = "\x93NUMPY";
constexpr size_t kMagicLen = 6;
// magic + version (2) + uint16 header length (2).
constexpr size_t kPreambleLen = kMagicLen + 4;
// numpy >= 1.x pads the header so the data starts on a 64-byte boundary.
constexpr size_t kAlignment = 64;

std::string shape_tuple(const std::vector<int64_t>& shape) {
  std::string out = "(";
  for (size_t i = 0; i < shape.size(); ++i) {
    if (i > 0) out += ", ";
    out += std::to_string(shape[i]);
  }
  if (shape.size() == 1) out += ",";  // a one-element tuple needs the trailing comma
  return out + ")";
}

int64_t element_count(const std::vector<int64_t>& shape, const std::string& path) {
  int64_t n = 1;
  for (int64_t d : shape) {
    if (d < 0) throw UsageError("write_npy '" + path + "': negative dimension in shape");
    n *= d;
  }
  return n;
}

[[noreturn]] void bad_header(const std::string& path, const std::string& what) {
  throw UsageError("npy file '" + path + "': bad header (" + what + ")");
}

// One shape item: a non-negative decimal integer, spaces around it allowed.
int64_t parse_dim(const std::string& item, const std::string& path) {
  const size_t a = item.find_first_not_of(' '), b = item.find_last_not_of(' ');
  const std::string digits = item.substr(a, b - a + 1);
  int64_t d = 0;
  const auto [end, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), d);
  if (ec != std::errc() || end != digits.data() + digits.size() || d < 0)
    bad_header(path, "shape item '" + digits + "' is not a dimension");
  return d;
}

// Parses the python dict literal numpy writes; only the three keys numpy defines. Every position
// is checked: the file may be anything (the fuzzer found std::stoll's exceptions escaping here).
void parse_header_dict(const std::string& dict, NpyArray& out, const std::string& path) {
  auto value_after = [&](const std::string& key) -> size_t {
    const size_t k = dict.find("'" + key + "'");
    if (k == std::string::npos) throw UsageError("npy file '" + path + "': header lacks " + key);
    const size_t colon = dict.find(':', k);
    const size_t v = colon == std::string::npos ? colon : dict.find_first_not_of(' ', colon + 1);
    if (v == std::string::npos) bad_header(path, key + " has no value");
    return v;
  };
  size_t p = value_after("descr");
  const size_t q = dict.find('\'', p + 1);
  if (dict[p] != '\'' || q == std::string::npos) bad_header(path, "descr is not a quoted string");
  out.descr = dict.substr(p + 1, q - p - 1);
  p = value_after("fortran_order");
  out.fortran_order = dict.compare(p, 4, "True") == 0;
  p = value_after("shape");
  const size_t close = dict.find(')', p);
  if (dict[p] != '(' || close == std::string::npos) bad_header(path, "shape is not a tuple");
  const std::string inner = dict.substr(p + 1, close - p - 1);
  out.shape.clear();
  size_t start = 0;
  while (start < inner.size()) {
    size_t comma = inner.find(',', start);
    if (comma == std::string::npos) comma = inner.size();
    const std::string item = inner.substr(start, comma - start);
    if (item.find_first_not_of(' ') != std::string::npos) out.shape.push_back(parse_dim(item, path));
    start = comma + 1;
  }
}

}  // namespace

const char* npy_descr(NpyDtype dtype) {
  switch (dtype) {
    case NpyDtype::F4: return "<f4";
    case NpyDtype::F8: return "<f8";
    case NpyDtype::U1: return "|u1";
    case NpyDtype::I4: return "<i4";
    case NpyDtype::I8: return "<i8";
    case NpyDtype::B1: return "|b1";
  }
  return "";
}

size_t npy_itemsize(NpyDtype dtype) {
  switch (dtype) {
    case NpyDtype::F4: return 4;
    case NpyDtype::F8: return 8;
    case NpyDtype::U1: return 1;
    case NpyDtype::I4: return 4;
    case NpyDtype::I8: return 8;
    case NpyDtype::B1: return 1;
  }
  return 0;
}

std::string npy_header(NpyDtype dtype, const std::vector<int64_t>& shape) {
  std::string dict = std::string("{'descr': '") + npy_descr(dtype) +
                     "', 'fortran_order': False, 'shape': " + shape_tuple(shape) + ", }";
  // Pad with spaces and end with '\n' so that preamble + dict is a multiple of 64 bytes.
  const size_t unpadded = kPreambleLen + dict.size() + 1;
  dict.append((kAlignment - unpadded % kAlignment) % kAlignment, ' ');
  dict += '\n';
  std::string header(kMagic, kMagicLen);
  header += static_cast<char>(1);  // major version
  header += static_cast<char>(0);  // minor version
  const uint16_t len = static_cast<uint16_t>(dict.size());
  header += static_cast<char>(len & 0xff);
  header += static_cast<char>(len >> 8);
  return header + dict;
}

void write_npy(const std::string& path, NpyDtype dtype, const std::vector<int64_t>& shape,
               const void* data) {
  const int64_t count = element_count(shape, path);
  std::unique_ptr<FILE, int (*)(FILE*)> file(std::fopen(path.c_str(), "wb"), &std::fclose);
  if (!file) throw UsageError("cannot write npy file '" + path + "': " + std::strerror(errno));
  const std::string header = npy_header(dtype, shape);
  const size_t bytes = static_cast<size_t>(count) * npy_itemsize(dtype);
  bool ok = std::fwrite(header.data(), 1, header.size(), file.get()) == header.size();
  if (ok && bytes > 0) ok = std::fwrite(data, 1, bytes, file.get()) == bytes;
  if (!ok || std::fflush(file.get()) != 0)
    throw UsageError("cannot write npy file '" + path + "': write failed");
}

NpyArray read_npy(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw UsageError("cannot open npy file '" + path + "'");
  char pre[kPreambleLen];
  if (!in.read(pre, kPreambleLen) || std::memcmp(pre, kMagic, kMagicLen) != 0)
    throw UsageError("'" + path + "' is not a .npy file");
  if (pre[6] != 1) throw UsageError("npy file '" + path + "': only format version 1.0 is read");
  const size_t header_len = static_cast<uint8_t>(pre[8]) | (static_cast<uint8_t>(pre[9]) << 8);
  std::string dict(header_len, '\0');
  if (!in.read(dict.data(), header_len)) throw UsageError("npy file '" + path + "': short header");
  NpyArray out;
  parse_header_dict(dict, out, path);
  out.bytes.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  return out;
}

}  // namespace hrssm::io
