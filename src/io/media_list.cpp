// list_media: the media files of a folder, in a stable order.
#include <algorithm>
#include <cctype>
#include <filesystem>
#include <system_error>

#include "common/error.h"
#include "io/video_reader.h"

namespace hrssm::io {

namespace {

bool is_media_extension(std::string ext) {
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  for (const char* known : {".mp4", ".mkv", ".avi", ".webm", ".mov", ".png", ".jpg", ".jpeg"}) {
    if (ext == known) return true;
  }
  return false;
}

}  // namespace

std::vector<std::string> list_media(const std::string& dir) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw UsageError("media folder not found: " + dir);
  std::vector<std::string> files;
  fs::directory_iterator it(dir, ec);
  if (ec) throw UsageError("cannot list media folder " + dir + ": " + ec.message());
  for (const fs::directory_entry& e : it) {
    if (e.is_regular_file(ec) && is_media_extension(e.path().extension().string())) {
      files.push_back(e.path().string());
    }
  }
  std::sort(files.begin(), files.end());
  return files;
}

}  // namespace hrssm::io
