// Chunk: preallocated storage for `capacity` consecutive transitions of one env stream.
//
// Structure of arrays inside one allocation, so that copying a run of steps into a batch is one
// memcpy per field: images (capacity x H x W x C uint8), actions (capacity x A float), reward
// (float), is_first and is_terminal (one 0/1 byte each). Memory is exactly the raw bytes plus
// alignment padding. In spill mode the allocation is a memory-mapped file, so the kernel can page
// old chunks out to disk (replay_on_disk).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "replay/replay_index.h"

namespace hrssm::replay {

struct StepLayout {
  int64_t image_bytes = 0;  // H * W * C
  int64_t action_dim = 0;
};

class Chunk {
 public:
  // spill_path empty: anonymous memory; else a file created (and later removed) at that path.
  Chunk(const StepLayout& layout, int64_t capacity, const std::string& spill_path);
  ~Chunk();
  Chunk(const Chunk&) = delete;
  Chunk& operator=(const Chunk&) = delete;

  int64_t capacity() const { return capacity_; }
  int64_t bytes() const { return bytes_; }

  uint8_t* image(int64_t i) { return base_ + i * layout_.image_bytes; }
  float* action(int64_t i) { return reinterpret_cast<float*>(base_ + action_offset_) + i * layout_.action_dim; }
  float* reward(int64_t i) { return reinterpret_cast<float*>(base_ + reward_offset_) + i; }
  uint8_t* is_first(int64_t i) { return base_ + first_offset_ + i; }
  uint8_t* is_terminal(int64_t i) { return base_ + terminal_offset_ + i; }
  const uint8_t* image(int64_t i) const { return const_cast<Chunk*>(this)->image(i); }
  const float* action(int64_t i) const { return const_cast<Chunk*>(this)->action(i); }
  const float* reward(int64_t i) const { return const_cast<Chunk*>(this)->reward(i); }
  const uint8_t* is_first(int64_t i) const { return const_cast<Chunk*>(this)->is_first(i); }
  const uint8_t* is_terminal(int64_t i) const { return const_cast<Chunk*>(this)->is_terminal(i); }

  int64_t used = 0;        // steps written
  int64_t live = 0;        // steps that belong to episodes still in the replay
  bool open = true;        // an env stream is still appending here
  // The files a save of the replay's folder holds this chunk's steps in, in order (replay_io.cpp).
  // Steps below `used` never change, so a later save only writes the steps past the last file.
  std::vector<IndexFile> saved;
  int64_t saved_steps() const { return saved.empty() ? 0 : saved.back().begin + saved.back().count; }

 private:
  StepLayout layout_;
  int64_t capacity_;
  int64_t action_offset_ = 0, reward_offset_ = 0, first_offset_ = 0, terminal_offset_ = 0;
  int64_t bytes_ = 0;
  uint8_t* base_ = nullptr;
  std::string spill_path_;
};

}  // namespace hrssm::replay
