// The file frame of a checkpoint (format 2), torch-free so that it can be fuzzed and tested
// without LibTorch: "HRSSMCK" NUL, then little-endian u32 format, u32 CRC-32C of the payload,
// u64 payload bytes, then the payload (the torch archive, a zip). A truncated or bit-flipped file
// is refused by name instead of failing somewhere inside the zip reader, or worse, loading.
// Format 1 files (a bare torch archive, from before the frame) still load, unchecked.
#pragma once

#include <cstdint>
#include <string>

namespace hrssm {

inline constexpr uint32_t kCheckpointFormat = 2;
inline constexpr size_t kCheckpointHeaderBytes = 8 + 4 + 4 + 8;

// The header to write in front of `payload`.
std::string checkpoint_frame_header(const std::string& payload);

// The payload of a checkpoint file's bytes (`file`, read from `path`, which only names it in
// errors), after checking the frame. Sets `legacy` and returns "" for a format-1 file (a bare zip
// archive), which the caller loads from the path. UsageError naming the path when the file has no
// header, a newer format, another length than its header says, or a wrong checksum.
std::string checkpoint_frame_payload(std::string file, const std::string& path, bool& legacy);

}  // namespace hrssm
