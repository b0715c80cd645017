// Background frames: clips (a video, an image folder, a still image, a procedural sequence),
// a list of clips (ClipSource) and a bounded, shared cache that decodes off the hot path.
//
// Every clip is stored already resized to the size the consumer needs (observation size for
// compositing, sky-texture size for DCS) and already grey when grey was asked for, so the
// per-frame work in the environment is a masked copy.
#pragma once

#include <condition_variable>
#include <cstdint>
#include <deque>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

namespace hrssm::distract {

struct Clip {
  int width = 0, height = 0, channels = 3;
  std::vector<std::vector<uint8_t>> frames;  // HWC, row 0 = top
  int size() const { return static_cast<int>(frames.size()); }
  size_t bytes() const { return frames.size() * static_cast<size_t>(width) * height * channels; }
};
using ClipPtr = std::shared_ptr<const Clip>;

// How clips are to be delivered.
struct FrameFormat {
  int width = 64, height = 64;
  bool gray = false;
  int max_frames = 0;  // per clip; 0 = all
  bool truncate = false;  // resize rounding: floor (torch, DMC-GB) instead of nearest (OpenCV)
  bool operator<(const FrameFormat& o) const;
};

// An ordered list of clips. load() may run on a background thread and must be thread-safe.
class ClipSource {
 public:
  virtual ~ClipSource() = default;
  virtual int size() const = 0;
  // Name for messages (a file path, "procedural:0#3").
  virtual std::string name(int i) const = 0;
  // The decoded clip, or null when it cannot be decoded (the caller warns and skips it).
  virtual ClipPtr load(int i, const FrameFormat& fmt) const = 0;
  // A key identifying the content (path or procedural variant), for sharing caches.
  virtual std::string key() const = 0;
};

// Bounded LRU cache of decoded clips with one background decode thread.
// get() returns a cached clip, waits for one being prefetched, or decodes it on the calling
// thread. Clips held by callers stay alive after eviction (shared_ptr); the cache itself keeps
// at most capacity_bytes (always at least the most recent clip).
class ClipCache {
 public:
  ClipCache(std::shared_ptr<const ClipSource> source, FrameFormat fmt, size_t capacity_bytes);
  ~ClipCache();
  ClipCache(const ClipCache&) = delete;
  ClipCache& operator=(const ClipCache&) = delete;

  int size() const { return source_->size(); }
  const ClipSource& source() const { return *source_; }
  const FrameFormat& format() const { return fmt_; }
  // Null when clip i cannot be decoded (a warning naming it is printed once).
  ClipPtr get(int i);
  // Queues clip i for decoding on the background thread (no-op when cached or queued).
  void prefetch(int i);
  // The first decodable clip at or after i, cycling within [0, n) (n <= 0: all clips).
  // Throws UsageError when none of them decodes.
  int first_good_from(int i, int n = 0);
  size_t cached_bytes() const;
  int decode_count() const;  // clips decoded so far (tests: cache behaviour)

  // A process-wide cache for (source key, format): environments with the same distraction share
  // decoded clips instead of holding one copy each.
  static std::shared_ptr<ClipCache> shared(std::shared_ptr<const ClipSource> source, FrameFormat fmt,
                                           size_t capacity_bytes);

 private:
  void worker();
  ClipPtr decode(int i, std::unique_lock<std::mutex>& lock);
  void insert(int i, ClipPtr clip);
  void evict();

  std::shared_ptr<const ClipSource> source_;
  FrameFormat fmt_;
  size_t capacity_;
  mutable std::mutex mu_;
  std::condition_variable cv_;
  std::map<int, ClipPtr> cached_;
  std::deque<int> lru_;  // front = least recently used
  std::vector<uint8_t> state_;  // 0 unknown, 1 queued, 2 decoding, 3 bad
  std::deque<int> queue_;
  size_t bytes_ = 0;
  int decodes_ = 0;
  bool stop_ = false;
  std::thread thread_;
};

}  // namespace hrssm::distract
