#include "replay/replay_index.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <filesystem>
#include <limits>
#include <map>

#include "common/error.h"
#include "common/json_int.h"
#include "common/rng_json.h"

namespace hrssm::replay {
namespace {

using nlohmann::json;

// Far more chunks than any replay holds (chunks_ is resized to the largest id + 1).
constexpr int64_t kMaxChunkId = int64_t{1} << 20;

// A wrong value: the file parses but cannot be what save() wrote.
struct Inconsistent {
  std::string what;
};

// j[key] as an integer in [lo, hi]; a string or an out-of-range number is Inconsistent.
int64_t int_in(const json& j, const char* key, int64_t lo, int64_t hi) {
  const json& v = j.at(key);
  const std::optional<int64_t> x = json_to_int64(v);
  if (!x || *x < lo || *x > hi)
    throw Inconsistent{std::string(key) + " " + v.dump() + " is not an integer in [" + std::to_string(lo) + ", " +
                       std::to_string(hi) + "]"};
  return *x;
}

uint64_t uint_of(const json& j, const char* key) {
  const json& v = j.at(key);
  const std::optional<uint64_t> x = json_to_uint64(v);
  if (!x) throw Inconsistent{std::string(key) + " " + v.dump() + " is not an unsigned integer"};
  return *x;
}

void check_format(const json& index, const IndexExpect& e, const std::string& dir) {
  if (index.at("version") != kReplayFormatVersion || index.at("height") != e.height ||
      index.at("width") != e.width || index.at("channels") != e.channels || index.at("action_dim") != e.action_dim)
    throw UsageError("replay load: '" + dir + "' holds another format or image/action size");
}

IndexChunk parse_chunk(const json& cj, const IndexExpect& e) {
  IndexChunk c;
  c.id = static_cast<size_t>(int_in(cj, "id", 0, kMaxChunkId));
  c.capacity = int_in(cj, "capacity", 1, std::max<int64_t>({e.chunk_steps, e.capacity, 1}));
  c.used = int_in(cj, "used", 0, c.capacity);
  if (cj.contains("bytes")) c.bytes = uint_of(cj, "bytes");
  if (cj.contains("crc32c")) c.crc32c = static_cast<uint32_t>(int_in(cj, "crc32c", 0, UINT32_MAX));
  return c;
}

// One episode; `used` maps each listed chunk id to its used steps.
IndexEpisode parse_episode(const json& ej, const std::map<size_t, int64_t>& used) {
  IndexEpisode ep;
  ep.id = uint_of(ej, "id");
  ep.env = static_cast<int>(int_in(ej, "env", 0, std::numeric_limits<int>::max()));
  ep.length = int_in(ej, "length", 0, std::numeric_limits<int64_t>::max());
  int64_t total = 0;
  for (const json& s : ej.at("spans")) {
    if (!s.is_array() || s.size() != 3) throw Inconsistent{"a span is not [chunk, begin, count]"};
    const json named = {{"chunk", s[0]}, {"begin", s[1]}, {"count", s[2]}};
    IndexSpan span;
    span.chunk = static_cast<int32_t>(int_in(named, "chunk", 0, kMaxChunkId));
    const auto it = used.find(static_cast<size_t>(span.chunk));
    if (it == used.end()) throw Inconsistent{"a span names chunk " + std::to_string(span.chunk) + ", which is not listed"};
    span.begin = int_in(named, "begin", 0, it->second);
    span.count = int_in(named, "count", 1, it->second - span.begin);
    total += span.count;
    ep.spans.push_back(span);
  }
  if (total != ep.length)
    throw Inconsistent{"episode " + std::to_string(ep.id) + " has length " + std::to_string(ep.length) + " but spans of " +
                       std::to_string(total) + " steps"};
  return ep;
}

ReplayIndex parse_checked(const json& index, const IndexExpect& expect) {
  ReplayIndex out;
  std::map<size_t, int64_t> used;
  for (const json& cj : index.at("chunks")) {
    out.chunks.push_back(parse_chunk(cj, expect));
    if (!used.emplace(out.chunks.back().id, out.chunks.back().used).second)
      throw Inconsistent{"chunk " + std::to_string(out.chunks.back().id) + " is listed twice"};
  }
  for (const json& ej : index.at("episodes")) out.episodes.push_back(parse_episode(ej, used));
  out.next_episode_id = uint_of(index, "next_episode_id");
  try {
    rng_from_json(index.at("rng"), out.rng);
  } catch (const UsageError& e) {
    throw Inconsistent{e.what()};
  }
  return out;
}

}  // namespace

ReplayIndex parse_replay_index(const std::string& text, const IndexExpect& expect, const std::string& dir) {
  const std::string index_path = (std::filesystem::path(dir) / "index.json").string();
  json index;
  try {
    index = json::parse(text);
  } catch (const json::exception& e) {
    throw UsageError("replay load: '" + index_path + "' is not valid JSON: " + e.what());
  }
  try {
    check_format(index, expect, dir);
    return parse_checked(index, expect);
  } catch (const json::exception& e) {
    throw UsageError("replay load: '" + index_path + "' is damaged: " + e.what());
  } catch (const Inconsistent& e) {
    throw UsageError("replay load: '" + index_path + "' is inconsistent: " + e.what);
  }
}

}  // namespace hrssm::replay
