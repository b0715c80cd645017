// A replay's index.json, read and checked without LibTorch (so that it can be fuzzed: fuzz/).
//
// Replay::load allocates chunks and copies steps on the index's word, so everything it relies on
// is checked here first: chunk ids are unique and bounded, 0 <= used <= capacity <= the replay's
// limits, every span lies inside the used steps of a chunk the index lists, and an episode's
// length is the sum of its spans. Integers must be JSON integers in range (no float casts).
//
// Two formats load. Version 1 (every save rewrote the folder): one chunk_<id>.bin per chunk with
// its used steps, size and CRC optional. Version 2 (incremental saves into one folder): each chunk
// lists the files that hold its steps, in order, each written once under a sequence-numbered name
// chunk_<seq>.bin that it keeps, with its first step, step count, size and CRC-32C; the files of
// a chunk cover [0, used) without gaps.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "common/rng.h"

namespace hrssm::replay {

inline constexpr int kReplayFormatVersion = 2;
inline constexpr int kReplayOldFormatVersion = 1;

// What the index must agree with: the loading replay's options.
struct IndexExpect {
  int64_t height = 0, width = 0, channels = 0, action_dim = 0;
  int64_t chunk_steps = 0;  // with capacity: no chunk may be larger than both
  int64_t capacity = 0;
};

// One file of a chunk's steps [begin, begin + count), field after field (replay_io.cpp).
struct IndexFile {
  std::string name;                // chunk_<n>.bin, inside the replay folder
  uint64_t seq = 0;                // n (version 2; the chunk id in version 1)
  int64_t begin = 0;
  int64_t count = 0;
  std::optional<uint64_t> bytes;   // absent in version-1 indexes from before the checks
  std::optional<uint32_t> crc32c;
};

struct IndexChunk {
  size_t id = 0;
  int64_t used = 0;
  int64_t capacity = 0;
  std::vector<IndexFile> files;    // cover [0, used) in order
};

// chunk_<n>.bin: n, or nothing for any other name.
std::optional<uint64_t> chunk_file_seq(const std::string& name);
std::string chunk_file_name(uint64_t seq);

struct IndexSpan {
  int32_t chunk = 0;
  int64_t begin = 0;
  int64_t count = 0;
};

struct IndexEpisode {
  uint64_t id = 0;
  int env = 0;
  int64_t length = 0;
  std::vector<IndexSpan> spans;
};

struct ReplayIndex {
  std::vector<IndexChunk> chunks;
  std::vector<IndexEpisode> episodes;
  uint64_t next_episode_id = 0;
  Rng rng;
};

// Parses the text of <dir>/<index_name>. UsageError naming the file when it is not JSON, is
// damaged (a key missing or of another type) or inconsistent, and naming `dir` when it holds
// another format or image/action size than `expect`.
ReplayIndex parse_replay_index(const std::string& text, const IndexExpect& expect, const std::string& dir,
                               const std::string& index_name = "index.json");

}  // namespace hrssm::replay
