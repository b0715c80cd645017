// NumPy .npy files (format version 1.0) written from raw, C-ordered buffers.
//
// Used to dump tensors for parity checks against the Python reference: numpy.load reads these
// files directly. Only the little-endian dtypes the project needs are supported. Torch-free.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace hrssm::io {

enum class NpyDtype { F4, F8, U1, I4, I8, B1 };

// numpy's descr string for a dtype: "<f4", "<f8", "|u1", "<i4", "<i8", "|b1".
const char* npy_descr(NpyDtype dtype);
// Bytes per element.
size_t npy_itemsize(NpyDtype dtype);

// The complete header (magic, version, length, dict, padding): a multiple of 64 bytes.
std::string npy_header(NpyDtype dtype, const std::vector<int64_t>& shape);

// Writes `data` (prod(shape) elements of `dtype`, C order) to `path`. Throws UsageError
// naming the path when it cannot be written, or when a dimension is negative.
void write_npy(const std::string& path, NpyDtype dtype, const std::vector<int64_t>& shape,
               const void* data);

// What a .npy header says; read_npy also returns the payload bytes.
struct NpyArray {
  std::string descr;
  bool fortran_order = false;
  std::vector<int64_t> shape;
  std::vector<uint8_t> bytes;
};

// Reads a version 1.0 file written by write_npy (or numpy). For checks and tests.
NpyArray read_npy(const std::string& path);

}  // namespace hrssm::io
