// PNG images through the project's libpng reader (io::read_png; distraction stills, tests).
//
// libpng refuses a chunk whose CRC does not match, and a fuzzer almost never guesses a CRC, so
// every mutation would stop at the first changed chunk. The harness recomputes each chunk's CRC
// first; what is left is what a file with valid checksums can do (a huge IHDR, bad IDAT, ...).
#include <zlib.h>

#include "common/error.h"
#include "fuzz_util.h"
#include "io/image.h"

namespace {

uint32_t be32(const uint8_t* p) { return uint32_t(p[0]) << 24 | uint32_t(p[1]) << 16 | uint32_t(p[2]) << 8 | p[3]; }

// Rewrites the CRC of every complete chunk after the 8-byte signature.
void fix_chunk_crcs(std::string& png) {
  auto* bytes = reinterpret_cast<uint8_t*>(png.data());
  size_t at = 8;
  while (at + 12 <= png.size()) {
    const uint32_t len = be32(bytes + at);
    if (len > png.size() - at - 12) break;
    const uint32_t crc = static_cast<uint32_t>(crc32(0, bytes + at + 4, len + 4));  // type + data
    for (int i = 0; i < 4; ++i) bytes[at + 8 + len + i] = static_cast<uint8_t>(crc >> (24 - 8 * i));
    at += 12 + len;
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::string png = hrssm::fuzz::as_text(data, size);
  fix_chunk_crcs(png);
  const std::string path =
      hrssm::fuzz::write_scratch(reinterpret_cast<const uint8_t*>(png.data()), png.size(), "input.png");
  try {
    (void)hrssm::io::read_png(path);
  } catch (const hrssm::UsageError&) {
  }
  return 0;
}
