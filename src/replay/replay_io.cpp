// Replay save/load: index.json (layout, episodes as spans, RNG state, each chunk's size and
// CRC-32C) + chunk_<id>.bin files holding the used part of each chunk's arrays, field after field.
// A chunk file whose size or checksum differs from the index is refused by name (an index
// without checksums, from before they were added, loads unchecked).
#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>

#include "common/atomic_file.h"
#include "common/crc32c.h"
#include "common/error.h"
#include "common/rng_json.h"
#include "replay/replay.h"

namespace hrssm::replay {
namespace {

namespace fs = std::filesystem;
constexpr int kFormatVersion = 1;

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
  nlohmann::json index = {{"version", kFormatVersion},       {"height", options_.height},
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
    // Each file is fsynced before the checkpoint that names this replay is written.
    atomic_write(path, [&](std::ostream& out) {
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
  atomic_write_text(index_path, index.dump());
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
  nlohmann::json index;
  try {
    index = nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    throw UsageError("replay load: '" + index_path + "' is not valid JSON: " + e.what());
  }
  if (index.at("version") != kFormatVersion || index.at("height") != options_.height ||
      index.at("width") != options_.width || index.at("channels") != options_.channels ||
      index.at("action_dim") != options_.action_dim)
    throw UsageError("replay load: '" + dir + "' holds another format or image/action size");

  std::lock_guard<std::mutex> lock(mutex_);
  clear();
  for (const auto& cj : index.at("chunks")) {
    const size_t id = cj.at("id").get<size_t>();
    if (chunks_.size() <= id) chunks_.resize(id + 1);
    std::string spill_path;
    if (!options_.spill_dir.empty())
      spill_path = (fs::path(options_.spill_dir) / ("chunk_" + std::to_string(spill_counter_++) + ".bin")).string();
    chunks_[id] = std::make_unique<Chunk>(layout_, cj.at("capacity").get<int64_t>(), spill_path);
    Chunk& c = *chunks_[id];
    c.used = cj.at("used").get<int64_t>();
    c.open = false;
    const std::string path = chunk_file(dir, id);
    std::ifstream data(path, std::ios::binary);
    uint32_t crc = 0;
    size_t total = 0;
    for (const auto& [ptr, bytes] : fields(c, layout_)) {
      data.read(reinterpret_cast<char*>(ptr), bytes);
      crc = crc32c(ptr, bytes, crc);
      total += bytes;
    }
    if (!data) throw UsageError("replay load: '" + path + "' is missing or short");
    if (cj.contains("bytes") && (cj.at("bytes").get<size_t>() != total || data.peek() != std::char_traits<char>::eof()))
      throw UsageError("replay load: '" + path + "' has another size than its index says");
    if (cj.contains("crc32c") && cj.at("crc32c").get<uint32_t>() != crc)
      throw UsageError("replay load: '" + path + "' is corrupt: its checksum does not match its content");
  }
  for (size_t id = 0; id < chunks_.size(); ++id)
    if (!chunks_[id]) free_ids_.push_back(static_cast<int32_t>(id));
  for (const auto& ej : index.at("episodes")) {
    Episode ep;
    ep.id = ej.at("id").get<uint64_t>();
    ep.env = ej.at("env").get<int>();
    ep.finished = true;  // the envs restart after a resume
    ep.length = ej.at("length").get<int64_t>();
    for (const auto& s : ej.at("spans")) {
      ep.spans.push_back(Span{s.at(0).get<int32_t>(), s.at(1).get<int64_t>(), s.at(2).get<int64_t>()});
      chunks_.at(ep.spans.back().chunk)->live += ep.spans.back().count;
    }
    size_ += ep.length;
    episodes_.push_back(std::move(ep));
  }
  next_episode_id_ = index.at("next_episode_id").get<uint64_t>();
  rng_from_json(index.at("rng"), rng_);
  for (size_t id = 0; id < chunks_.size(); ++id)
    if (chunks_[id] && chunks_[id]->live == 0) release_chunk(static_cast<int32_t>(id));
  if (size_ > options_.capacity) evict();
}

}  // namespace hrssm::replay
