// Replay save/load: an index (layout, episodes as spans, RNG state, each chunk's files with their
// first step, step count, size and CRC-32C; replay/replay_index.h) + chunk files each holding a
// run of one chunk's steps, field after field. A file whose size or checksum differs from the
// index is refused by name (a version-1 index without checksums loads unchecked).
#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <set>

#include "common/atomic_file.h"
#include "common/crc32c.h"
#include "common/error.h"
#include "common/rng_json.h"
#include "replay/replay.h"
#include "replay/replay_index.h"

namespace hrssm::replay {
namespace {

namespace fs = std::filesystem;

// The five fields of steps [begin, begin + count) as (pointer, bytes) pairs, in file order.
std::vector<std::pair<uint8_t*, size_t>> fields(Chunk& c, const StepLayout& layout, int64_t begin, int64_t count) {
  const size_t n = static_cast<size_t>(count);
  return {{c.image(begin), n * static_cast<size_t>(layout.image_bytes)},
          {reinterpret_cast<uint8_t*>(c.action(begin)), n * static_cast<size_t>(layout.action_dim) * sizeof(float)},
          {reinterpret_cast<uint8_t*>(c.reward(begin)), n * sizeof(float)},
          {c.is_first(begin), n},
          {c.is_terminal(begin), n}};
}

// One past the largest chunk_<n>.bin in `dir` (0 when none), so that no new file reuses a name.
uint64_t next_free_seq(const std::string& dir) {
  uint64_t next = 0;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec))
    if (const auto seq = chunk_file_seq(e.path().filename().string())) next = std::max(next, *seq + 1);
  return next;
}

nlohmann::json file_json(const IndexFile& f) {
  return {{"name", f.name}, {"begin", f.begin}, {"count", f.count}, {"bytes", f.bytes.value_or(0)},
          {"crc32c", f.crc32c.value_or(0)}};
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

// What save() copies under the lock: the index without the new files' checksums, and the steps
// to write (their memory stays valid and unchanged: the chunk is held, and steps below `used`
// are never written again).
struct Replay::SaveSnapshot {
  struct Pending {
    std::shared_ptr<Chunk> chunk;
    size_t entry = 0;  // the chunk's place in `chunks`
    IndexFile file;
  };
  nlohmann::json index;
  std::vector<IndexChunk> chunks;
  std::vector<Pending> pending;
  int64_t steps = 0;
};

Replay::SaveSnapshot Replay::snapshot_for_save(const std::string& dir) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (saved_dir_ != dir) {  // another folder: nothing of this replay is there yet
    for (const auto& c : chunks_)
      if (c) c->saved.clear();
    next_file_seq_ = std::max(next_file_seq_, next_free_seq(dir));
    saved_dir_ = dir;
  }
  SaveSnapshot snap;
  snap.steps = size_;
  snap.index = {{"version", kReplayFormatVersion},       {"height", options_.height},
                {"width", options_.width},               {"channels", options_.channels},
                {"action_dim", options_.action_dim},     {"next_episode_id", next_episode_id_},
                {"rng", rng_to_json(rng_)}};
  for (size_t id = 0; id < chunks_.size(); ++id) {
    if (!chunks_[id]) continue;
    Chunk& c = *chunks_[id];
    IndexChunk ic{id, c.used, c.capacity(), c.saved};
    if (c.used > c.saved_steps()) {
      IndexFile f;
      f.seq = next_file_seq_++;
      f.name = chunk_file_name(f.seq);
      f.begin = c.saved_steps();
      f.count = c.used - f.begin;
      snap.pending.push_back({chunks_[id], snap.chunks.size(), f});
    }
    snap.chunks.push_back(std::move(ic));
  }
  nlohmann::json episodes = nlohmann::json::array();
  for (const Episode& ep : episodes_) {
    nlohmann::json spans = nlohmann::json::array();
    for (const Span& s : ep.spans) spans.push_back({s.chunk, s.begin, s.count});
    episodes.push_back({{"id", ep.id}, {"env", ep.env}, {"finished", ep.finished}, {"length", ep.length}, {"spans", spans}});
  }
  snap.index["episodes"] = std::move(episodes);
  return snap;
}

SaveResult Replay::save(const std::string& dir, const std::string& index_name) {
  fs::create_directories(dir);
  const auto t0 = std::chrono::steady_clock::now();
  SaveSnapshot snap = snapshot_for_save(dir);
  SaveResult result;
  result.locked_seconds = seconds_since(t0);
  result.index = index_name;
  result.steps = snap.steps;
  try {
    for (SaveSnapshot::Pending& p : snap.pending) {
      uint32_t crc = 0;
      size_t total = 0;
      // In place: no index names this file until it and the folder are on disk.
      write_synced((fs::path(dir) / p.file.name).string(), [&](std::ostream& out) {
        for (const auto& [ptr, bytes] : fields(*p.chunk, layout_, p.file.begin, p.file.count)) {
          out.write(reinterpret_cast<const char*>(ptr), static_cast<std::streamsize>(bytes));
          crc = crc32c(ptr, bytes, crc);
          total += bytes;
        }
      });
      p.file.bytes = total;
      p.file.crc32c = crc;
      snap.chunks[p.entry].files.push_back(p.file);
      result.bytes_written += total;
      ++result.files_written;
    }
    if (!snap.pending.empty()) sync_directory(dir);  // the new names before the index that names them
    nlohmann::json chunks = nlohmann::json::array();
    for (const IndexChunk& ic : snap.chunks) {
      nlohmann::json files = nlohmann::json::array();
      for (const IndexFile& f : ic.files) {
        files.push_back(file_json(f));
        result.files.push_back(f.name);
      }
      chunks.push_back({{"id", ic.id}, {"used", ic.used}, {"capacity", ic.capacity}, {"files", files}});
    }
    snap.index["chunks"] = std::move(chunks);
    const std::string text = snap.index.dump();
    atomic_write_text((fs::path(dir) / index_name).string(), text);
    result.bytes_written += text.size();
  } catch (...) {
    std::error_code ec;
    for (const SaveSnapshot::Pending& p : snap.pending) fs::remove(fs::path(dir) / p.file.name, ec);
    throw;
  }
  std::lock_guard<std::mutex> lock(mutex_);
  for (const SaveSnapshot::Pending& p : snap.pending) p.chunk->saved.push_back(p.file);
  return result;
}

void Replay::remove_unnamed_files(const std::string& dir, const SaveResult& saved) {
  std::set<std::string> named(saved.files.begin(), saved.files.end());
  named.insert(saved.index);
  std::vector<fs::path> unnamed;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.is_regular_file() && !named.count(e.path().filename().string())) unnamed.push_back(e.path());
  for (const fs::path& p : unnamed) fs::remove(p);
}

void Replay::load(const std::string& dir, int64_t expected_steps, const std::string& index_name) {
  const auto empty = [this] {
    std::lock_guard<std::mutex> lock(mutex_);
    clear();
  };
  const std::string index_path = (fs::path(dir) / index_name).string();
  try {
    load_index(dir, index_name);
    if (expected_steps >= 0 && size() != expected_steps)
      throw UsageError("replay load: '" + dir + "' holds " + std::to_string(size()) + " steps, its checkpoint names " +
                       std::to_string(expected_steps));
  } catch (const UsageError&) {
    empty();
    throw;
  } catch (const nlohmann::json::exception& e) {
    empty();
    throw UsageError("replay load: '" + index_path + "' is damaged: " + e.what());
  } catch (const std::out_of_range& e) {  // a span naming a chunk that is not there
    empty();
    throw UsageError("replay load: '" + index_path + "' is inconsistent: " + e.what());
  }
}

void Replay::load_index(const std::string& dir, const std::string& index_name) {
  const std::string index_path = (fs::path(dir) / index_name).string();
  std::ifstream in(index_path);
  if (!in) throw UsageError("replay load: cannot read '" + index_path + "'");
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const IndexExpect expect{options_.height, options_.width,      options_.channels,
                           options_.action_dim, options_.chunk_steps, options_.capacity};
  // Checked before anything is allocated: ids, sizes and spans are trusted below.
  ReplayIndex index = parse_replay_index(text, expect, dir, index_name);

  std::lock_guard<std::mutex> lock(mutex_);
  clear();
  size_t chunk_slots = 0;
  for (const IndexChunk& ic : index.chunks) chunk_slots = std::max(chunk_slots, ic.id + 1);
  chunks_.resize(chunk_slots);
  for (const IndexChunk& ic : index.chunks) load_chunk(dir, ic);
  for (size_t id = 0; id < chunks_.size(); ++id)
    if (!chunks_[id]) free_ids_.push_back(static_cast<int32_t>(id));
  for (IndexEpisode& ie : index.episodes) {
    Episode ep;
    ep.id = ie.id;
    ep.env = ie.env;
    ep.finished = true;  // the envs restart after a resume
    ep.length = ie.length;
    for (const IndexSpan& s : ie.spans) {
      ep.spans.push_back(Span{s.chunk, s.begin, s.count});
      chunks_.at(s.chunk)->live += s.count;
    }
    size_ += ep.length;
    episodes_.push_back(std::move(ep));
  }
  next_episode_id_ = index.next_episode_id;
  rng_ = index.rng;
  for (size_t id = 0; id < chunks_.size(); ++id)
    if (chunks_[id] && chunks_[id]->live == 0) release_chunk(static_cast<int32_t>(id));
  if (size_ > options_.capacity) evict();
  // The loaded files stay where they are: the next save into this folder writes only new steps.
  saved_dir_ = dir;
  next_file_seq_ = next_free_seq(dir);
}

// Allocates chunk `ic.id` and fills its used steps from its files, checking sizes and checksums.
void Replay::load_chunk(const std::string& dir, const IndexChunk& ic) {
  std::string spill_path;
  if (!options_.spill_dir.empty())
    spill_path = (fs::path(options_.spill_dir) / ("chunk_" + std::to_string(spill_counter_++) + ".bin")).string();
  chunks_[ic.id] = std::make_shared<Chunk>(layout_, ic.capacity, spill_path);
  Chunk& c = *chunks_[ic.id];
  c.used = ic.used;
  c.open = false;
  for (IndexFile f : ic.files) {
    const std::string path = (fs::path(dir) / f.name).string();
    std::ifstream data(path, std::ios::binary);
    uint32_t crc = 0;
    size_t total = 0;
    for (const auto& [ptr, bytes] : fields(c, layout_, f.begin, f.count)) {
      data.read(reinterpret_cast<char*>(ptr), static_cast<std::streamsize>(bytes));
      crc = crc32c(ptr, bytes, crc);
      total += bytes;
    }
    if (!data) throw UsageError("replay load: '" + path + "' is missing or short");
    if (f.bytes && (*f.bytes != total || data.peek() != std::char_traits<char>::eof()))
      throw UsageError("replay load: '" + path + "' has another size than its index says");
    if (f.crc32c && *f.crc32c != crc)
      throw UsageError("replay load: '" + path + "' is corrupt: its checksum does not match its content");
    f.bytes = total;
    f.crc32c = crc;
    c.saved.push_back(f);
  }
}

}  // namespace hrssm::replay
