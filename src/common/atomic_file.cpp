#include "common/atomic_file.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "common/error.h"

namespace hrssm {
namespace {

namespace fs = std::filesystem;

constexpr const char* kTempMarker = ".part-";

void fsync_path(const std::string& path, int flags) {
  const int fd = ::open(path.c_str(), flags);
  if (fd < 0) throw IoError("cannot open '" + path + "' to sync it: " + std::strerror(errno));
  const int rc = ::fsync(fd);
  const int err = errno;
  ::close(fd);
  if (rc != 0) throw IoError("cannot sync '" + path + "' to disk: " + std::strerror(err));
}

// Fills `file` through `write` and fsyncs it; errors name `shown` (the file the caller means).
// On failure `file` is removed.
void write_and_sync(const std::string& file, const std::string& shown,
                    const std::function<void(std::ostream&)>& write) {
  try {
    {
      std::ofstream out(file, std::ios::binary | std::ios::trunc);
      if (!out) throw_write_error("cannot create '" + file + "'", errno);
      write(out);
      out.flush();
      if (!out) throw_write_error("cannot write '" + shown + "'", errno);
    }
    fsync_path(file, O_RDONLY);
  } catch (...) {
    std::remove(file.c_str());
    throw;
  }
}

// Renames the finished, synced `temp` over `path` and makes the rename durable; on failure
// `temp` is removed and `path` keeps its old content.
void rename_over(const std::string& temp, const std::string& path) {
  if (std::rename(temp.c_str(), path.c_str()) != 0) {
    const int err = errno;
    std::remove(temp.c_str());
    throw IoError("cannot rename '" + temp + "' to '" + path + "': " + std::strerror(err));
  }
  sync_directory(fs::absolute(path).parent_path().string());
}

}  // namespace

bool is_io_failure(int err) { return err == 0 || err == ENOSPC || err == EDQUOT || err == EFBIG || err == EIO; }

void throw_write_error(const std::string& what, int err) {
  const std::string message = what + ": " + std::strerror(err);
  if (is_io_failure(err)) throw IoError(message + " (disk full?)");
  throw UsageError(message);
}

std::string temp_path_for(const std::string& path) {
  const fs::path target(path);
  const std::string name = "." + target.stem().string() + kTempMarker + std::to_string(::getpid()) +
                           target.extension().string();
  return (target.parent_path() / name).string();
}

bool is_temp_file_name(const std::string& file_name) {
  return !file_name.empty() && file_name[0] == '.' && file_name.find(kTempMarker) != std::string::npos;
}

std::vector<std::string> find_temp_files(const std::string& dir, bool recursive) {
  std::vector<std::string> found;
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return found;
  const auto visit = [&](const fs::directory_entry& e) {
    if (e.is_regular_file(ec) && is_temp_file_name(e.path().filename().string())) found.push_back(e.path().string());
  };
  if (recursive) {
    for (const auto& e : fs::recursive_directory_iterator(dir, ec)) visit(e);
  } else {
    for (const auto& e : fs::directory_iterator(dir, ec)) visit(e);
  }
  return found;
}

std::vector<std::string> remove_temp_files(const std::string& dir) {
  std::vector<std::string> removed = find_temp_files(dir, /*recursive=*/false);
  for (const auto& path : removed) std::remove(path.c_str());
  return removed;
}

void sync_directory(const std::string& dir) { fsync_path(dir, O_RDONLY | O_DIRECTORY); }

void commit_temp_file(const std::string& temp, const std::string& path) {
  try {
    fsync_path(temp, O_RDONLY);
  } catch (...) {
    std::remove(temp.c_str());
    throw;
  }
  rename_over(temp, path);
}

void atomic_write(const std::string& path, const std::function<void(std::ostream&)>& write) {
  const fs::path target = fs::absolute(path);
  fs::create_directories(target.parent_path());
  const std::string temp = temp_path_for(target.string());
  write_and_sync(temp, target.string(), write);
  rename_over(temp, target.string());
}

void write_synced(const std::string& path, const std::function<void(std::ostream&)>& write) {
  write_and_sync(path, path, write);
}

void atomic_write_text(const std::string& path, const std::string& content) {
  atomic_write(path, [&](std::ostream& out) { out << content; });
}

}  // namespace hrssm
