#include "replay/replay_index.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <filesystem>
#include <limits>
#include <map>
#include <set>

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

// The format version, after checking the image and action sizes.
int check_format(const json& index, const IndexExpect& e, const std::string& dir) {
  const json& version = index.at("version");
  if ((version != kReplayFormatVersion && version != kReplayOldFormatVersion) || index.at("height") != e.height ||
      index.at("width") != e.width || index.at("channels") != e.channels || index.at("action_dim") != e.action_dim)
    throw UsageError("replay load: '" + dir + "' holds another format or image/action size");
  return version.get<int>();
}

// Bytes of one step in a chunk file: image, actions, reward, is_first, is_terminal.
int64_t step_bytes(const IndexExpect& e) { return e.height * e.width * e.channels + 4 * e.action_dim + 4 + 1 + 1; }

// Version 1: the chunk's one file chunk_<id>.bin with all its used steps.
void parse_old_file(const json& cj, IndexChunk& c) {
  IndexFile f;
  f.name = chunk_file_name(c.id);
  f.seq = c.id;
  f.count = c.used;
  if (cj.contains("bytes")) f.bytes = uint_of(cj, "bytes");
  if (cj.contains("crc32c")) f.crc32c = static_cast<uint32_t>(int_in(cj, "crc32c", 0, UINT32_MAX));
  if (c.used > 0 || f.bytes) c.files.push_back(f);
}

// Version 2: the files listed, contiguous from step 0 to `used`, each of exactly its steps' size.
void parse_files(const json& cj, const IndexExpect& e, IndexChunk& c) {
  int64_t next = 0;
  for (const json& fj : cj.at("files")) {
    IndexFile f;
    f.name = fj.at("name").get<std::string>();
    const std::optional<uint64_t> seq = chunk_file_seq(f.name);
    if (!seq) throw Inconsistent{"file name " + json(f.name).dump() + " is not chunk_<n>.bin"};
    f.seq = *seq;
    f.begin = int_in(fj, "begin", next, next);
    f.count = int_in(fj, "count", 1, c.used - next);
    f.bytes = uint_of(fj, "bytes");
    if (*f.bytes != static_cast<uint64_t>(f.count * step_bytes(e)))
      throw Inconsistent{f.name + " is listed with " + std::to_string(*f.bytes) + " bytes for " +
                         std::to_string(f.count) + " steps"};
    f.crc32c = static_cast<uint32_t>(int_in(fj, "crc32c", 0, UINT32_MAX));
    next += f.count;
    c.files.push_back(f);
  }
  if (next != c.used)
    throw Inconsistent{"chunk " + std::to_string(c.id) + " has " + std::to_string(c.used) + " used steps but files of " +
                       std::to_string(next)};
}

IndexChunk parse_chunk(const json& cj, const IndexExpect& e, int version) {
  IndexChunk c;
  c.id = static_cast<size_t>(int_in(cj, "id", 0, kMaxChunkId));
  c.capacity = int_in(cj, "capacity", 1, std::max<int64_t>({e.chunk_steps, e.capacity, 1}));
  c.used = int_in(cj, "used", 0, c.capacity);
  if (version == kReplayOldFormatVersion)
    parse_old_file(cj, c);
  else
    parse_files(cj, e, c);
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

ReplayIndex parse_checked(const json& index, const IndexExpect& expect, int version) {
  ReplayIndex out;
  std::map<size_t, int64_t> used;
  std::set<uint64_t> seqs;
  for (const json& cj : index.at("chunks")) {
    out.chunks.push_back(parse_chunk(cj, expect, version));
    for (const IndexFile& f : out.chunks.back().files)
      if (!seqs.insert(f.seq).second) throw Inconsistent{f.name + " is listed twice"};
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

std::optional<uint64_t> chunk_file_seq(const std::string& name) {
  constexpr const char* kPrefix = "chunk_";
  constexpr const char* kSuffix = ".bin";
  if (name.size() <= 10 || name.compare(0, 6, kPrefix) != 0 || name.compare(name.size() - 4, 4, kSuffix) != 0)
    return std::nullopt;
  const std::string digits = name.substr(6, name.size() - 10);
  if (digits.size() > 19 || digits.find_first_not_of("0123456789") != std::string::npos) return std::nullopt;
  return std::stoull(digits);
}

std::string chunk_file_name(uint64_t seq) { return "chunk_" + std::to_string(seq) + ".bin"; }

ReplayIndex parse_replay_index(const std::string& text, const IndexExpect& expect, const std::string& dir,
                               const std::string& index_name) {
  const std::string index_path = (std::filesystem::path(dir) / index_name).string();
  json index;
  try {
    index = json::parse(text);
  } catch (const json::exception& e) {
    throw UsageError("replay load: '" + index_path + "' is not valid JSON: " + e.what());
  }
  try {
    const int version = check_format(index, expect, dir);
    return parse_checked(index, expect, version);
  } catch (const json::exception& e) {
    throw UsageError("replay load: '" + index_path + "' is damaged: " + e.what());
  } catch (const Inconsistent& e) {
    throw UsageError("replay load: '" + index_path + "' is inconsistent: " + e.what);
  }
}

}  // namespace hrssm::replay
