// CRC-32C (Castagnoli): TFRecord framing, checkpoint and replay checksums.
#pragma once

#include <cstddef>
#include <cstdint>

namespace hrssm {

uint32_t crc32c(const void* data, size_t size, uint32_t crc = 0);
// TFRecord's masked CRC: rotate right by 15 and add a constant, so that CRCs of data that
// itself contains CRCs stay well distributed.
uint32_t masked_crc32c(const void* data, size_t size);

}  // namespace hrssm
