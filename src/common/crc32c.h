// CRC-32C (Castagnoli): TFRecord framing, checkpoint and replay checksums.
//
// crc32c() uses the CPU's CRC instructions where it has them (x86 SSE4.2, checked at run time;
// ARMv8 CRC, when the compiler targets it) and a table otherwise; all give the same value.
#pragma once

#include <cstddef>
#include <cstdint>

namespace hrssm {

uint32_t crc32c(const void* data, size_t size, uint32_t crc = 0);
// The portable byte-at-a-time table version (the reference the hardware paths are tested against).
uint32_t crc32c_table(const void* data, size_t size, uint32_t crc = 0);
// Whether crc32c() runs on CRC instructions on this machine.
bool crc32c_hardware();
// TFRecord's masked CRC: rotate right by 15 and add a constant, so that CRCs of data that
// itself contains CRCs stay well distributed.
uint32_t masked_crc32c(const void* data, size_t size);

}  // namespace hrssm
