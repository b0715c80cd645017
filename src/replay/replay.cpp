#include "replay/replay.h"

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <stdexcept>

#include "common/error.h"

namespace hrssm::replay {

void visit(fields::Visitor& v, ReplayOptions& o) {
  v.block("replay");
  v.field("size", o.capacity);
  v.field("chunk", o.chunk_steps);
  HRSSM_FIELD(v, o, seed);
  HRSSM_FIELD(v, o, on_disk);
}

ReplayOptions::ReplayOptions() { fields::load_defaults(*this); }

// Where one batch row lives in the output tensors.
struct Replay::RowTarget {
  uint8_t* image;
  float* action;
  float* reward;
  uint8_t* is_first;
  uint8_t* is_terminal;
};

namespace {

Batch empty_batch(int64_t b, int64_t t, const ReplayOptions& o, bool pinned) {
  const auto opts = torch::TensorOptions().device(torch::kCPU).pinned_memory(pinned);
  Batch out;
  out.image = torch::empty({b, t, o.height, o.width, o.channels}, opts.dtype(torch::kUInt8));
  out.action = torch::empty({b, t, o.action_dim}, opts.dtype(torch::kFloat32));
  out.reward = torch::empty({b, t}, opts.dtype(torch::kFloat32));
  out.is_first = torch::empty({b, t}, opts.dtype(torch::kBool));
  out.is_terminal = torch::empty({b, t}, opts.dtype(torch::kBool));
  return out;
}

bool same_shape(const Batch& s, int64_t b, int64_t t) {
  return s.reward.defined() && s.reward.size(0) == b && s.reward.size(1) == t;
}

// True when no tensor outside the replay still refers to the batch's memory.
bool unreferenced(const Batch& s) {
  for (const torch::Tensor* t : {&s.image, &s.action, &s.reward, &s.is_first, &s.is_terminal})
    if (t->storage().use_count() > 1) return false;
  return true;
}

constexpr size_t kMaxPooledBatches = 3;

}  // namespace

Rng replay_rng(uint64_t run_seed, int64_t replay_seed) {
  if (replay_seed >= 0) return Rng(static_cast<uint64_t>(replay_seed));
  return Rng(run_seed).fork("replay");
}

Replay::Replay(const ReplayOptions& options, Rng rng) : options_(options), rng_(rng) {
  if (options.height <= 0 || options.width <= 0 || options.channels <= 0 || options.action_dim < 0 ||
      options.num_envs <= 0 || options.capacity <= 0 || options.chunk_steps <= 0)
    throw UsageError("replay: image size, envs, capacity (dataset_size) and replay_chunk must be positive");
  layout_.image_bytes = int64_t{options.height} * options.width * options.channels;
  layout_.action_dim = options.action_dim;
  if (!options.spill_dir.empty()) std::filesystem::create_directories(options.spill_dir);
  streams_.resize(options.num_envs);
}

Replay::~Replay() = default;

int32_t Replay::new_chunk(int64_t capacity) {
  std::string spill_path;
  if (!options_.spill_dir.empty())
    spill_path = (std::filesystem::path(options_.spill_dir) / ("chunk_" + std::to_string(spill_counter_++) + ".bin")).string();
  auto chunk = std::make_shared<Chunk>(layout_, capacity, spill_path);
  if (!free_ids_.empty()) {
    const int32_t id = free_ids_.back();
    free_ids_.pop_back();
    chunks_[id] = std::move(chunk);
    return id;
  }
  chunks_.push_back(std::move(chunk));
  return static_cast<int32_t>(chunks_.size() - 1);
}

void Replay::release_chunk(int32_t id) {
  chunks_[id].reset();
  free_ids_.push_back(id);
}

void Replay::finish(Stream& stream) {
  if (stream.has_episode) stream.episode->finished = true;
  stream.has_episode = false;
}

void Replay::add(int env, const Transition& step) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (env < 0 || env >= options_.num_envs) throw std::out_of_range("replay: env index out of range");
  Stream& stream = streams_[env];
  if (step.is_first) {
    finish(stream);
    episodes_.push_back(Episode{next_episode_id_++, env, false, 0, {}});
    stream.episode = std::prev(episodes_.end());
    stream.has_episode = true;
  } else if (!stream.has_episode) {
    throw std::logic_error("replay: env " + std::to_string(env) + " must start its episode with is_first");
  }
  if (stream.chunk < 0 || chunks_[stream.chunk]->used == chunks_[stream.chunk]->capacity()) {
    if (stream.chunk >= 0) {
      chunks_[stream.chunk]->open = false;
      if (chunks_[stream.chunk]->live == 0) release_chunk(stream.chunk);
    }
    stream.chunk = new_chunk(options_.chunk_steps);
  }
  Chunk& chunk = *chunks_[stream.chunk];
  Episode& ep = *stream.episode;
  if (ep.spans.empty() || ep.spans.back().chunk != stream.chunk) ep.spans.push_back(Span{stream.chunk, chunk.used, 0});
  const int64_t i = chunk.used;
  std::memcpy(chunk.image(i), step.image, static_cast<size_t>(layout_.image_bytes));
  if (step.action)
    std::memcpy(chunk.action(i), step.action, sizeof(float) * static_cast<size_t>(layout_.action_dim));
  else
    std::fill_n(chunk.action(i), layout_.action_dim, 0.f);
  *chunk.reward(i) = step.reward;
  *chunk.is_first(i) = step.is_first;
  *chunk.is_terminal(i) = step.is_terminal;
  ++chunk.used;
  ++chunk.live;
  ++ep.spans.back().count;
  ++ep.length;
  ++size_;
  if (step.is_terminal) finish(stream);
  if (size_ > options_.capacity) evict();
}

void Replay::end_episode(int env) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (env < 0 || env >= options_.num_envs) throw std::out_of_range("replay: env index out of range");
  finish(streams_[env]);
}

void Replay::evict() {
  // Oldest finished episodes first; an episode still being written is never cut, so the
  // replay can exceed its capacity by at most the unfinished episodes.
  for (auto it = episodes_.begin(); it != episodes_.end() && size_ > options_.capacity;) {
    auto next = std::next(it);
    if (it->finished) drop(it);
    it = next;
  }
}

void Replay::drop(std::list<Episode>::iterator it) {
  for (const Span& span : it->spans) {
    Chunk& chunk = *chunks_[span.chunk];
    chunk.live -= span.count;
    if (chunk.live == 0 && !chunk.open) release_chunk(span.chunk);
  }
  size_ -= it->length;
  episodes_.erase(it);
}

void Replay::copy_steps(const Episode& ep, int64_t start, int64_t count, const RowTarget& row, int64_t pos) const {
  const int64_t a = layout_.action_dim;
  for (const Span& span : ep.spans) {
    if (count == 0) break;
    if (start >= span.count) {
      start -= span.count;
      continue;
    }
    const int64_t n = std::min(count, span.count - start);
    const Chunk& c = *chunks_[span.chunk];
    const int64_t i = span.begin + start;
    std::memcpy(row.image + pos * layout_.image_bytes, c.image(i), static_cast<size_t>(n * layout_.image_bytes));
    std::memcpy(row.action + pos * a, c.action(i), sizeof(float) * static_cast<size_t>(n * a));
    std::memcpy(row.reward + pos, c.reward(i), sizeof(float) * static_cast<size_t>(n));
    std::memcpy(row.is_first + pos, c.is_first(i), static_cast<size_t>(n));
    std::memcpy(row.is_terminal + pos, c.is_terminal(i), static_cast<size_t>(n));
    pos += n;
    count -= n;
    start = 0;
  }
}

Batch Replay::sample(int64_t batch, int64_t length, const torch::Device& device) {
  if (batch <= 0 || length <= 0) throw UsageError("replay: batch_size and batch_length must be positive");
  std::lock_guard<std::mutex> lock(mutex_);
  // Episodes with < 2 steps get weight 0: the reference rejects and redraws them, which gives
  // the same distribution.
  std::vector<const Episode*> candidates;
  std::vector<int64_t> cumulative;
  int64_t total = 0;
  for (const Episode& ep : episodes_) {
    if (ep.length < 2) continue;
    total += ep.length;
    candidates.push_back(&ep);
    cumulative.push_back(total);
  }
  if (candidates.empty()) throw std::runtime_error("replay: no episode with 2 or more steps to sample");
  const auto pick = [&]() -> const Episode& {
    const int64_t r = static_cast<int64_t>(rng_.randint(static_cast<uint64_t>(total)));
    return *candidates[std::upper_bound(cumulative.begin(), cumulative.end(), r) - cumulative.begin()];
  };

  const bool on_cpu = device.is_cpu();
  // Off the CPU: the pinned staging buffer is reused and copied to the device once per field.
  // On the CPU the result is handed out: a pooled batch is reused only once the caller has
  // dropped every tensor of it (fresh 12 MB allocations cost ~40x the copy, page faults).
  if (!on_cpu && !same_shape(staging_, batch, length)) staging_ = empty_batch(batch, length, options_, true);
  Batch host = on_cpu ? cpu_batch(batch, length) : staging_;

  const int64_t a = layout_.action_dim;
  for (int64_t b = 0; b < batch; ++b) {
    const RowTarget row{host.image.data_ptr<uint8_t>() + b * length * layout_.image_bytes,
                        host.action.data_ptr<float>() + b * length * a,
                        host.reward.data_ptr<float>() + b * length,
                        reinterpret_cast<uint8_t*>(host.is_first.data_ptr<bool>()) + b * length,
                        reinterpret_cast<uint8_t*>(host.is_terminal.data_ptr<bool>()) + b * length};
    const Episode& first = pick();
    const int64_t start = static_cast<int64_t>(rng_.randint(static_cast<uint64_t>(first.length - 1)));
    int64_t pos = std::min(length, first.length - start);
    copy_steps(first, start, pos, row, 0);
    row.is_first[0] = 1;
    while (pos < length) {
      const Episode& next = pick();
      const int64_t n = std::min(length - pos, next.length);
      copy_steps(next, 0, n, row, pos);
      row.is_first[pos] = 1;
      pos += n;
    }
  }
  if (on_cpu) return host;
  return Batch{host.image.to(device), host.action.to(device), host.reward.to(device),
                      host.is_first.to(device), host.is_terminal.to(device)};
}

Batch Replay::cpu_batch(int64_t batch, int64_t length) {
  for (const Batch& pooled : cpu_pool_)
    if (same_shape(pooled, batch, length) && unreferenced(pooled)) return pooled;
  Batch fresh = empty_batch(batch, length, options_, false);
  if (cpu_pool_.size() < kMaxPooledBatches) cpu_pool_.push_back(fresh);
  return fresh;
}

int64_t Replay::size() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return size_;
}

int64_t Replay::memory_bytes() const {
  std::lock_guard<std::mutex> lock(mutex_);
  int64_t bytes = 0;
  for (const auto& c : chunks_)
    if (c) bytes += c->bytes();
  return bytes;
}

std::vector<int64_t> Replay::episode_lengths() const {
  std::lock_guard<std::mutex> lock(mutex_);
  std::vector<int64_t> out;
  for (const Episode& ep : episodes_) out.push_back(ep.length);
  return out;
}

void Replay::clear() {
  episodes_.clear();
  chunks_.clear();
  free_ids_.clear();
  streams_.assign(options_.num_envs, Stream{});
  size_ = 0;
  saved_dir_.clear();
}

}  // namespace hrssm::replay
