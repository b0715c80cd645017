// An exclusive advisory lock on a file (flock(2)), held while the object lives.
//
// The kernel drops the lock when the holding process exits or is killed, so a crashed run never
// leaves a stale lock behind. The holder writes its pid into the file so that a refused caller
// can say who holds it. Used for run directories: one `hrssm train` per logdir at a time.
#pragma once

#include <memory>
#include <optional>
#include <string>

namespace hrssm {

class FileLock {
 public:
  // Creates `path` if needed and takes the lock without waiting; nullptr when another process
  // holds it. Throws std::runtime_error when the file cannot be opened.
  static std::unique_ptr<FileLock> try_acquire(const std::string& path);
  ~FileLock();
  FileLock(const FileLock&) = delete;
  FileLock& operator=(const FileLock&) = delete;

 private:
  explicit FileLock(int fd) : fd_(fd) {}
  int fd_;
};

// Whether some process holds the lock on `path` now (false when the file does not exist).
bool file_is_locked(const std::string& path);
// The pid the holder wrote into `path`, if the file holds one.
std::optional<long> lock_holder_pid(const std::string& path);

}  // namespace hrssm
