// Shared by the libFuzzer harnesses (see docs/fuzzing.md).
//
// Most parsers under test read a path, not a buffer: the input is written to a scratch file in a
// per-process folder first (libFuzzer's -fork/-jobs workers each get their own). A parser passes
// an input when it returns or throws hrssm::UsageError, the project's error for bad user input;
// any other exception escapes to libFuzzer, which reports it as a crash like a sanitizer finding.
#pragma once

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>

namespace hrssm::fuzz {

// <tmp>/hrssm-fuzz-<pid>/, created on first use.
inline const std::filesystem::path& scratch_dir() {
  static const std::filesystem::path dir = [] {
    auto d = std::filesystem::temp_directory_path() / ("hrssm-fuzz-" + std::to_string(::getpid()));
    std::filesystem::create_directories(d);
    return d;
  }();
  return dir;
}

// Writes the input to scratch_dir()/name (replacing the last input) and returns that path.
inline std::string write_scratch(const uint8_t* data, size_t size, const std::string& name) {
  const std::filesystem::path path = scratch_dir() / name;
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  return path.string();
}

inline std::string as_text(const uint8_t* data, size_t size) {
  return std::string(reinterpret_cast<const char*>(data), size);
}

}  // namespace hrssm::fuzz
