// The replay buffer of docs/spec.md §2 and §8.
//
// Transitions are stored per env stream into preallocated chunks (replay/chunk.h); an episode is a
// list of spans over its env's chunks. Unfinished episodes are sampleable while they grow (the
// reference's live cache). Capacity counts transitions; when it is exceeded the oldest finished
// episodes are dropped and chunks whose steps are all dropped are released.
//
// sample(B, T) follows the reference's sample_episodes exactly: each row independently picks an
// episode with probability proportional to its length (episodes with < 2 steps are never
// picked), starts uniformly in [0, len-2], takes up to T steps, and fills the rest of the row from
// the START of further randomly picked episodes; is_first is forced true at row position 0 and at
// every junction.
//
// Thread safety: add/end_episode/sample/save may be called from different threads (one mutex).
// save() holds the mutex only to copy the index (episodes, chunk list); it writes the chunk files
// outside it (stored steps never change, and a chunk stays alive while a save holds it), so adding
// and sampling go on during a save. One save at a time.
#pragma once

#include <torch/torch.h>

#include <cstdint>
#include <list>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "common/fields.h"
#include "common/rng.h"
#include "replay/batch.h"
#include "replay/chunk.h"

namespace hrssm::replay {

struct IndexChunk;  // replay/replay_index.h

// What one save() wrote, and what the index it wrote names.
struct SaveResult {
  std::string index;               // the index file's name in the folder
  std::vector<std::string> files;  // the chunk files that index names
  int64_t steps = 0;               // transitions the index holds
  uint64_t bytes_written = 0;      // chunk files and index written by this save
  int64_t files_written = 0;       // chunk files written by this save
  double locked_seconds = 0;       // time in the save's locked part, waiting for the mutex included
};

// The config's `replay` block and the shapes the run gives: the driver fills the step shape and
// env count from the envs, spill_dir from on_disk, and draws the Rng from seed (replay_rng).
struct ReplayOptions {
  int64_t capacity{};     // replay.size: transitions
  int64_t chunk_steps{};  // replay.chunk: transitions per chunk
  int64_t seed{};         // replay_rng's replay_seed; the Replay takes the Rng itself
  bool on_disk{};         // chunks in memory-mapped files under spill_dir
  int height = 64;
  int width = 64;
  int channels = 3;
  int action_dim = 1;
  int num_envs = 1;
  std::string spill_dir;  // non-empty: chunks are memory-mapped files here (replay.on_disk)
  ReplayOptions();        // configs/configs.yaml's values
};
// The replay block. capacity and chunk_steps keep their names (keys size and chunk):
// Replay::size() is the transitions stored, and the replay's files use chunk_steps too.
void visit(fields::Visitor& v, ReplayOptions& o);

// The replay's random stream: replay_seed (config replay.seed) < 0 gives the run seed's "replay"
// stream (the project's rule: everything derives from the run seed); replay_seed >= 0 gives
// Rng(replay_seed). The reference always seeds its sampler with 0 (docs/spec.md §11.16):
// replay.seed = 0 mimics that.
Rng replay_rng(uint64_t run_seed, int64_t replay_seed);

// One step as an env produced it; pointers are only read during add().
struct Transition {
  const uint8_t* image = nullptr;  // H x W x C, row 0 on top
  const float* action = nullptr;   // action_dim floats; nullptr = zeros (the reset step)
  float reward = 0.f;
  bool is_first = false;
  bool is_terminal = false;
};


class Replay {
 public:
  Replay(const ReplayOptions& options, Rng rng);
  ~Replay();

  // Appends a step of env `env`. is_first starts a new episode (ending the env's previous one);
  // the first step of every env stream must be is_first. is_terminal ends the episode.
  void add(int env, const Transition& step);
  // Ends the env's current episode without a terminal step (time limit); optional.
  void end_episode(int env);

  // B rows of T steps as described above, on `device` (host data is gathered into a pinned
  // staging buffer and copied once when the device is not the CPU). Throws std::runtime_error
  // when no episode has 2 or more steps yet.
  Batch sample(int64_t batch, int64_t length, const torch::Device& device = torch::kCPU);

  int64_t size() const;          // transitions stored (config replay.size is the capacity)
  int64_t memory_bytes() const;  // bytes of chunk storage allocated
  const ReplayOptions& options() const { return options_; }
  Rng& rng() { return rng_; }

  // Save to / load from a directory for resuming: an index file (`index_name`) + chunk files.
  // Saves into the same folder are incremental: a chunk file is written once under a
  // sequence-numbered name it keeps, and a save writes only the steps added since the last save
  // (one new file per chunk that grew) plus the index; files named by an earlier index are never
  // rewritten. Everything is fsynced (files, then folder) before the index, and the index
  // (written atomically) before save() returns, so an index on disk always names complete files.
  // A failed save removes what it wrote and throws (IoError when the system refuses a write).
  // After load every episode counts as finished: each env's next step must be is_first.
  SaveResult save(const std::string& dir, const std::string& index_name = "index.json");
  // Reads an index of either format (replay/replay_index.h). UsageError naming the file when a
  // file is missing, short, corrupt (checksum) or inconsistent, or (expected_steps >= 0) holds
  // another number of steps; the replay is then empty.
  void load(const std::string& dir, int64_t expected_steps = -1, const std::string& index_name = "index.json");
  // Deletes every file directly in `dir` that `saved` does not name: chunks dropped since, older
  // indexes, a killed save's leftovers. Call once the checkpoint naming `saved.index` is on disk.
  static void remove_unnamed_files(const std::string& dir, const SaveResult& saved);

  // For tests: the episode lengths, oldest first.
  std::vector<int64_t> episode_lengths() const;

 private:
  struct Span {
    int32_t chunk;
    int64_t begin;
    int64_t count;
  };
  struct Episode {
    uint64_t id = 0;
    int env = 0;
    bool finished = false;
    int64_t length = 0;
    std::vector<Span> spans;
  };
  struct Stream {  // one env's writing position
    bool has_episode = false;
    std::list<Episode>::iterator episode;
    int32_t chunk = -1;
  };
  struct RowTarget;

  int32_t new_chunk(int64_t capacity);
  void release_chunk(int32_t id);
  void finish(Stream& stream);
  void evict();
  void drop(std::list<Episode>::iterator it);
  void copy_steps(const Episode& ep, int64_t start, int64_t count, const RowTarget& row, int64_t pos) const;
  void clear();
  struct SaveSnapshot;
  SaveSnapshot snapshot_for_save(const std::string& dir);
  void load_index(const std::string& dir, const std::string& index_name);
  void load_chunk(const std::string& dir, const IndexChunk& chunk);
  Batch cpu_batch(int64_t batch, int64_t length);

  ReplayOptions options_;
  StepLayout layout_;
  Rng rng_;
  mutable std::mutex mutex_;
  std::list<Episode> episodes_;  // oldest first; stable iterators for the streams
  std::vector<std::shared_ptr<Chunk>> chunks_;  // index = chunk id; null once released (a save may still hold it)
  std::vector<int32_t> free_ids_;
  std::vector<Stream> streams_;
  uint64_t next_episode_id_ = 0;
  int64_t size_ = 0;
  int64_t spill_counter_ = 0;
  std::string saved_dir_;  // the folder the chunks' `saved` files are in; empty: none
  uint64_t next_file_seq_ = 0;  // the next chunk file name there
  // Reused pinned staging buffers for non-CPU devices.
  Batch staging_;
  // CPU batches handed out earlier, reused once nobody else holds them.
  std::vector<Batch> cpu_pool_;
};

}  // namespace hrssm::replay
