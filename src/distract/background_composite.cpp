#include "distract/background_composite.h"

#include <string>

#include "common/error.h"

namespace hrssm::distract {

BackgroundCompositeHook::BackgroundCompositeHook(BackgroundKey key, std::shared_ptr<ClipCache> cache,
                                                 uint64_t seed)
    : key_(key), cache_(std::move(cache)), rng_(seed), channels_(cache_->format().gray ? 1 : 3) {}

void BackgroundCompositeHook::reseed(uint64_t seed) {
  rng_.reseed(seed);
  pending_clip_ = -1;
}

void BackgroundCompositeHook::on_reset(env::Physics& p) {
  key_.bind(p.m);
  ++episode_;
  start_episode();
}

int BackgroundCompositeHook::next_random_clip() {
  const int n = cache_->size();
  const int current = pending_clip_ >= 0 ? pending_clip_ : static_cast<int>(rng_.randint(n));
  pending_clip_ = static_cast<int>(rng_.randint(n));
  cache_->prefetch(pending_clip_);
  return current;
}

void BackgroundCompositeHook::check_size(int width, int height) const {
  const FrameFormat& f = cache_->format();
  if (f.width != width || f.height != height)
    throw UsageError("distraction frames are " + std::to_string(f.width) + "x" + std::to_string(f.height) +
                     " but the observation is " + std::to_string(width) + "x" + std::to_string(height) +
                     "; set DistractionSpec width/height to the observation size");
}

void BackgroundCompositeHook::composite(const env::Physics& p, uint8_t* rgb, const int32_t* seg, int width,
                                        int height, int agent_step) {
  if (episode_ < 0) return;  // rendered before the first reset: nothing chosen yet
  check_size(width, height);
  const bool fresh = episode_ != last_episode_ || agent_step != last_step_;
  last_episode_ = episode_;
  last_step_ = agent_step;
  const uint8_t* bg = frame(agent_step, fresh);
  key_.bind(p.m);
  const int n = width * height;
  key_.mask(rgb, seg, n, mask_);
  replace_background(rgb, mask_.data(), bg, channels_, n);
}

}  // namespace hrssm::distract
