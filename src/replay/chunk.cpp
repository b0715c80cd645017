#include "replay/chunk.h"

#include <fcntl.h>
#include <sys/mman.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <new>

#include "common/error.h"

namespace hrssm::replay {
namespace {

constexpr int64_t kAlign = 64;  // keeps the float arrays aligned whatever the image size
int64_t align_up(int64_t x) { return (x + kAlign - 1) / kAlign * kAlign; }

uint8_t* map_file(const std::string& path, int64_t bytes) {
  const int fd = ::open(path.c_str(), O_RDWR | O_CREAT | O_TRUNC, 0644);
  if (fd < 0) throw UsageError("replay_on_disk: cannot create '" + path + "': " + std::strerror(errno));
  if (::ftruncate(fd, bytes) != 0) {
    ::close(fd);
    throw UsageError("replay_on_disk: cannot size '" + path + "': " + std::strerror(errno));
  }
  void* p = ::mmap(nullptr, static_cast<size_t>(bytes), PROT_READ | PROT_WRITE, MAP_SHARED, fd, 0);
  ::close(fd);  // the mapping keeps the file alive
  if (p == MAP_FAILED) throw UsageError("replay_on_disk: cannot map '" + path + "': " + std::strerror(errno));
  return static_cast<uint8_t*>(p);
}

}  // namespace

Chunk::Chunk(const StepLayout& layout, int64_t capacity, const std::string& spill_path)
    : layout_(layout), capacity_(capacity), spill_path_(spill_path) {
  action_offset_ = align_up(capacity * layout.image_bytes);
  reward_offset_ = align_up(action_offset_ + capacity * layout.action_dim * 4);
  first_offset_ = align_up(reward_offset_ + capacity * 4);
  terminal_offset_ = first_offset_ + capacity;
  bytes_ = align_up(terminal_offset_ + capacity);
  if (spill_path_.empty()) {
    // Uninitialised on purpose: pages are only touched when written.
    base_ = new uint8_t[static_cast<size_t>(bytes_)];
  } else {
    base_ = map_file(spill_path_, bytes_);
  }
}

Chunk::~Chunk() {
  if (spill_path_.empty()) {
    delete[] base_;
  } else {
    ::munmap(base_, static_cast<size_t>(bytes_));
    ::unlink(spill_path_.c_str());
  }
}

}  // namespace hrssm::replay
