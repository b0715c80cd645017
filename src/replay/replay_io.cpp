// Replay save/load: index.json (layout, episodes as spans, RNG state, each chunk's size and
// CRC-32C) + chunk_<id>.bin files holding the used part of each chunk's arrays, field after field.
// A chunk file whose size or checksum differs from the index is refused by name (an index
// without checksums, from before they were added, loads unchecked).
#include <nlohmann/json.hpp>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iterator>

#include "common/atomic_file.h"
#include "common/crc32c.h"
#include "common/error.h"
#include "common/rng_json.h"
#include "replay/replay.h"
#include "replay/replay_index.h"

namespace hrssm::replay {
namespace {

namespace fs = std::filesystem;

std::string chunk_file(const std::string& dir, size_t id) {
  return (fs::path(dir) / ("chunk_" + std::to_string(id) + ".bin")).string();
}

// The five fields of steps [0, used) as (pointer, bytes) pairs, in file order.
std::vector<std::pair<uint8_t*, size_t>> fields(Chunk& c, const StepLayout& layout) {
  const size_t n = static_cast<size_t>(c.used);
  return {{c.image(0), n * static_cast<size_t>(layout.image_bytes)},
          {reinterpret_cast<uint8_t*>(c.action(0)), n * static_cast<size_t>(layout.action_dim) * sizeof(float)},
          {reinterpret_cast<uint8_t*>(c.reward(0)), n * sizeof(float)},
          {c.is_first(0), n},
          {c.is_terminal(0), n}};
}

}  // namespace

void Replay::save(const std::string& dir) const {
  std::lock_guard<std::mutex> lock(mutex_);
  fs::create_directories(dir);
  nlohmann::json index = {{"version", kReplayFormatVersion},       {"height", options_.height},
                          {"width", options_.width},         {"channels", options_.channels},
                          {"action_dim", options_.action_dim}, {"next_episode_id", next_episode_id_},
                          {"rng", rng_to_json(rng_)}};
  nlohmann::json chunks = nlohmann::json::array();
  for (size_t id = 0; id < chunks_.size(); ++id) {
    if (!chunks_[id]) continue;
    Chunk& c = *chunks_[id];
    const std::string path = chunk_file(dir, id);
    uint32_t crc = 0;
    size_t total = 0;
    // Written in place: the checkpoint names this folder only after save() returns, when every
    // file and the folder itself are on disk.
    write_synced(path, [&](std::ostream& out) {
      for (const auto& [ptr, bytes] : fields(c, layout_)) {
        out.write(reinterpret_cast<const char*>(ptr), bytes);
        crc = crc32c(ptr, bytes, crc);
        total += bytes;
      }
    });
    chunks.push_back({{"id", id}, {"used", c.used}, {"capacity", c.capacity()}, {"bytes", total}, {"crc32c", crc}});
  }
  index["chunks"] = chunks;
  nlohmann::json episodes = nlohmann::json::array();
  for (const Episode& ep : episodes_) {
    nlohmann::json spans = nlohmann::json::array();
    for (const Span& s : ep.spans) spans.push_back({s.chunk, s.begin, s.count});
    episodes.push_back({{"id", ep.id}, {"env", ep.env}, {"finished", ep.finished}, {"length", ep.length}, {"spans", spans}});
  }
  index["episodes"] = episodes;
  const std::string index_path = (fs::path(dir) / "index.json").string();
  write_synced(index_path, [&](std::ostream& out) { out << index.dump(); });
  sync_directory(dir);
}

void Replay::load(const std::string& dir, int64_t expected_steps) {
  const auto empty = [this] {
    std::lock_guard<std::mutex> lock(mutex_);
    clear();
  };
  const std::string index_path = (fs::path(dir) / "index.json").string();
  try {
    load_index(dir);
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

void Replay::load_index(const std::string& dir) {
  const std::string index_path = (fs::path(dir) / "index.json").string();
  std::ifstream in(index_path);
  if (!in) throw UsageError("replay load: cannot read '" + index_path + "'");
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const IndexExpect expect{options_.height, options_.width,      options_.channels,
                           options_.action_dim, options_.chunk_steps, options_.capacity};
  // Checked before anything is allocated: ids, sizes and spans are trusted below.
  ReplayIndex index = parse_replay_index(text, expect, dir);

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
}

// Allocates chunk `ic.id` and fills its used steps from its file, checking size and checksum.
void Replay::load_chunk(const std::string& dir, const IndexChunk& ic) {
  std::string spill_path;
  if (!options_.spill_dir.empty())
    spill_path = (fs::path(options_.spill_dir) / ("chunk_" + std::to_string(spill_counter_++) + ".bin")).string();
  chunks_[ic.id] = std::make_unique<Chunk>(layout_, ic.capacity, spill_path);
  Chunk& c = *chunks_[ic.id];
  c.used = ic.used;
  c.open = false;
  const std::string path = chunk_file(dir, ic.id);
  std::ifstream data(path, std::ios::binary);
  uint32_t crc = 0;
  size_t total = 0;
  for (const auto& [ptr, bytes] : fields(c, layout_)) {
    data.read(reinterpret_cast<char*>(ptr), bytes);
    crc = crc32c(ptr, bytes, crc);
    total += bytes;
  }
  if (!data) throw UsageError("replay load: '" + path + "' is missing or short");
  if (ic.bytes && (*ic.bytes != total || data.peek() != std::char_traits<char>::eof()))
    throw UsageError("replay load: '" + path + "' has another size than its index says");
  if (ic.crc32c && *ic.crc32c != crc)
    throw UsageError("replay load: '" + path + "' is corrupt: its checksum does not match its content");
}

}  // namespace hrssm::replay
