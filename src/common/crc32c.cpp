#include "common/crc32c.h"

#include <array>
#include <cstring>

#if defined(__x86_64__) || defined(__i386__)
#include <nmmintrin.h>
#define HRSSM_CRC32C_X86 1
#elif defined(__aarch64__) && defined(__ARM_FEATURE_CRC32)
#include <arm_acle.h>
#define HRSSM_CRC32C_ARM 1
#endif

namespace hrssm {
namespace {

constexpr uint32_t kPolynomial = 0x82F63B78u;  // Castagnoli, bit-reversed

std::array<uint32_t, 256> make_table() {
  std::array<uint32_t, 256> table{};
  for (uint32_t i = 0; i < 256; ++i) {
    uint32_t c = i;
    for (int k = 0; k < 8; ++k) c = (c & 1) ? (c >> 1) ^ kPolynomial : c >> 1;
    table[i] = c;
  }
  return table;
}

// The raw (not inverted) update over bytes, shared by the table version and the hardware tails.
uint32_t table_update(uint32_t crc, const uint8_t* p, size_t size) {
  static const std::array<uint32_t, 256> table = make_table();
  for (size_t i = 0; i < size; ++i) crc = table[(crc ^ p[i]) & 0xff] ^ (crc >> 8);
  return crc;
}

#if defined(HRSSM_CRC32C_X86)
// Compiled for SSE4.2 alone, so the rest of the program still runs on CPUs without it.
__attribute__((target("sse4.2"))) uint32_t hardware_update(uint32_t crc, const uint8_t* p, size_t size) {
  for (; size > 0 && (reinterpret_cast<uintptr_t>(p) & 7) != 0; --size) crc = _mm_crc32_u8(crc, *p++);
  uint64_t c = crc;
  for (; size >= 8; size -= 8, p += 8) {
    uint64_t word;
    std::memcpy(&word, p, 8);
    c = _mm_crc32_u64(c, word);
  }
  crc = static_cast<uint32_t>(c);
  for (; size > 0; --size) crc = _mm_crc32_u8(crc, *p++);
  return crc;
}
bool detect_hardware() { return __builtin_cpu_supports("sse4.2"); }
#elif defined(HRSSM_CRC32C_ARM)
uint32_t hardware_update(uint32_t crc, const uint8_t* p, size_t size) {
  for (; size > 0 && (reinterpret_cast<uintptr_t>(p) & 7) != 0; --size) crc = __crc32cb(crc, *p++);
  for (; size >= 8; size -= 8, p += 8) {
    uint64_t word;
    std::memcpy(&word, p, 8);
    crc = __crc32cd(crc, word);
  }
  for (; size > 0; --size) crc = __crc32cb(crc, *p++);
  return crc;
}
bool detect_hardware() { return true; }  // the compiler was told the CPU has the instructions
#else
uint32_t hardware_update(uint32_t crc, const uint8_t* p, size_t size) { return table_update(crc, p, size); }
bool detect_hardware() { return false; }
#endif

}  // namespace

bool crc32c_hardware() {
  static const bool available = detect_hardware();
  return available;
}

uint32_t crc32c_table(const void* data, size_t size, uint32_t crc) {
  return ~table_update(~crc, static_cast<const uint8_t*>(data), size);
}

uint32_t crc32c(const void* data, size_t size, uint32_t crc) {
  if (!crc32c_hardware()) return crc32c_table(data, size, crc);
  return ~hardware_update(~crc, static_cast<const uint8_t*>(data), size);
}

uint32_t masked_crc32c(const void* data, size_t size) {
  const uint32_t crc = crc32c(data, size);
  return ((crc >> 15) | (crc << 17)) + 0xa282ead8u;
}

}  // namespace hrssm
