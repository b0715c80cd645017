#include "common/checkpoint_frame.h"

#include "common/crc32c.h"
#include "common/error.h"

namespace hrssm {
namespace {

constexpr char kMagic[8] = {'H', 'R', 'S', 'S', 'M', 'C', 'K', '\0'};

void put_le(std::string& out, uint64_t value, int bytes) {
  for (int i = 0; i < bytes; ++i) out.push_back(static_cast<char>((value >> (8 * i)) & 0xff));
}

uint64_t get_le(const std::string& in, size_t at, int bytes) {
  uint64_t v = 0;
  for (int i = 0; i < bytes; ++i) v |= static_cast<uint64_t>(static_cast<unsigned char>(in[at + i])) << (8 * i);
  return v;
}

}  // namespace

std::string checkpoint_frame_header(const std::string& payload) {
  std::string header(kMagic, sizeof kMagic);
  put_le(header, kCheckpointFormat, 4);
  put_le(header, crc32c(payload.data(), payload.size()), 4);
  put_le(header, payload.size(), 8);
  return header;
}

std::string checkpoint_frame_payload(std::string file, const std::string& path, bool& legacy) {
  legacy = false;
  if (file.size() >= 4 && file.compare(0, 4, "PK\x03\x04") == 0) {
    legacy = true;
    return {};
  }
  if (file.size() < kCheckpointHeaderBytes || file.compare(0, sizeof kMagic, kMagic, sizeof kMagic) != 0)
    throw UsageError("'" + path + "' is not an hrssm checkpoint (" + std::to_string(file.size()) + " bytes, no header)");
  const uint64_t format = get_le(file, 8, 4);
  if (format > kCheckpointFormat)
    throw UsageError("checkpoint '" + path + "' has format " + std::to_string(format) + "; this program reads up to " +
                     std::to_string(kCheckpointFormat) + " (a newer hrssm wrote it)");
  const uint64_t crc = get_le(file, 12, 4);
  const uint64_t bytes = get_le(file, 16, 8);
  if (file.size() - kCheckpointHeaderBytes != bytes)
    throw UsageError("checkpoint '" + path + "' is truncated or damaged: it holds " +
                     std::to_string(file.size() - kCheckpointHeaderBytes) + " of " + std::to_string(bytes) +
                     " payload bytes");
  file.erase(0, kCheckpointHeaderBytes);
  if (crc32c(file.data(), file.size()) != crc)
    throw UsageError("checkpoint '" + path + "' is corrupt: its checksum does not match its content");
  return file;
}

}  // namespace hrssm
