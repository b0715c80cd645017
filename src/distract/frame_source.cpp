#include "distract/frame_source.h"

#include <algorithm>
#include <cstdio>
#include <tuple>

#include "common/error.h"

namespace hrssm::distract {

bool FrameFormat::operator<(const FrameFormat& o) const {
  return std::tie(width, height, gray, max_frames, truncate) <
         std::tie(o.width, o.height, o.gray, o.max_frames, o.truncate);
}

enum : uint8_t { kUnknown = 0, kQueued = 1, kDecoding = 2, kBad = 3 };

ClipCache::ClipCache(std::shared_ptr<const ClipSource> source, FrameFormat fmt, size_t capacity_bytes)
    : source_(std::move(source)), fmt_(fmt), capacity_(capacity_bytes), state_(source_->size(), kUnknown) {
  thread_ = std::thread([this] { worker(); });
}

ClipCache::~ClipCache() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    stop_ = true;
  }
  cv_.notify_all();
  thread_.join();
}

ClipPtr ClipCache::get(int i) {
  std::unique_lock<std::mutex> lock(mu_);
  for (;;) {
    if (auto it = cached_.find(i); it != cached_.end()) {
      lru_.erase(std::find(lru_.begin(), lru_.end(), i));
      lru_.push_back(i);
      return it->second;
    }
    if (state_[i] == kBad) return nullptr;
    if (state_[i] != kDecoding) break;
    cv_.wait(lock);  // the background thread is decoding it
  }
  if (state_[i] == kQueued) queue_.erase(std::find(queue_.begin(), queue_.end(), i));
  return decode(i, lock);
}

void ClipCache::prefetch(int i) {
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (cached_.count(i) || state_[i] != kUnknown) return;
    state_[i] = kQueued;
    queue_.push_back(i);
  }
  cv_.notify_all();
}

int ClipCache::first_good_from(int i, int n) {
  if (n <= 0 || n > size()) n = size();
  for (int k = 0; k < n; ++k) {
    const int j = (i + k) % n;
    if (get(j)) return j;
  }
  throw UsageError("distraction source '" + source_->key() + "': none of its " + std::to_string(n) +
                   " clips could be decoded");
}

size_t ClipCache::cached_bytes() const {
  std::lock_guard<std::mutex> lock(mu_);
  return bytes_;
}

int ClipCache::decode_count() const {
  std::lock_guard<std::mutex> lock(mu_);
  return decodes_;
}

// Called with the lock held; releases it while decoding.
ClipPtr ClipCache::decode(int i, std::unique_lock<std::mutex>& lock) {
  state_[i] = kDecoding;
  lock.unlock();
  ClipPtr clip;
  std::string error;
  try {
    clip = source_->load(i, fmt_);
    if (clip && clip->frames.empty()) clip = nullptr;
  } catch (const std::exception& e) {
    error = e.what();
  }
  lock.lock();
  ++decodes_;
  if (clip) {
    state_[i] = kUnknown;
    insert(i, clip);
  } else {
    state_[i] = kBad;
    std::fprintf(stderr, "warning: distraction clip '%s' has no decodable frames%s%s; skipping it\n",
                 source_->name(i).c_str(), error.empty() ? "" : ": ", error.c_str());
  }
  cv_.notify_all();
  return clip;
}

void ClipCache::insert(int i, ClipPtr clip) {
  bytes_ += clip->bytes();
  cached_[i] = std::move(clip);
  lru_.push_back(i);
  evict();
}

void ClipCache::evict() {
  while (bytes_ > capacity_ && lru_.size() > 1) {
    const int victim = lru_.front();
    lru_.pop_front();
    bytes_ -= cached_[victim]->bytes();
    cached_.erase(victim);
  }
}

void ClipCache::worker() {
  std::unique_lock<std::mutex> lock(mu_);
  for (;;) {
    cv_.wait(lock, [this] { return stop_ || !queue_.empty(); });
    if (stop_) return;
    const int i = queue_.front();
    queue_.pop_front();
    if (state_[i] != kQueued) continue;
    decode(i, lock);
  }
}

std::shared_ptr<ClipCache> ClipCache::shared(std::shared_ptr<const ClipSource> source, FrameFormat fmt,
                                             size_t capacity_bytes) {
  static std::mutex mu;
  static std::map<std::pair<std::string, FrameFormat>, std::weak_ptr<ClipCache>> caches;
  std::lock_guard<std::mutex> lock(mu);
  auto& slot = caches[{source->key(), fmt}];
  if (auto c = slot.lock()) return c;
  auto c = std::make_shared<ClipCache>(std::move(source), fmt, capacity_bytes);
  slot = c;
  return c;
}

}  // namespace hrssm::distract
