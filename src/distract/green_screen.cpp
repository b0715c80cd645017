#include "distract/green_screen.h"

namespace hrssm::distract {

env::VisualStyle green_screen_style(const env::VisualStyle& base, bool hard) {
  const env::Rgb green{0.2, 0.8, 0.2};
  env::VisualStyle s = base;
  s.sky_rgb1 = s.sky_rgb2 = s.sky_mark = green;
  if (hard) s.grid_rgb1 = s.grid_rgb2 = s.grid_mark = green;
  return s;
}

GreenScreenHook::GreenScreenHook(BackgroundKey key, std::shared_ptr<ClipCache> cache, bool hard,
                                 Playback playback, uint64_t seed)
    : BackgroundCompositeHook(key, std::move(cache), seed), hard_(hard), playback_(playback) {
  if (playback_ == Playback::Sequence) cache_->prefetch(1 % cache_->size());
}

void GreenScreenHook::reseed(uint64_t seed) {
  BackgroundCompositeHook::reseed(seed);
  sequence_ = 0;
}

std::optional<env::VisualStyle> GreenScreenHook::episode_style(const env::VisualStyle& base) {
  return green_screen_style(base, hard_);
}

void GreenScreenHook::start_episode() {
  const int n = cache_->size();
  if (playback_ == Playback::Sequence) {
    sequence_ = (sequence_ + 1) % n;
    clip_index_ = cache_->first_good_from(sequence_);
    cache_->prefetch((sequence_ + 1) % n);
    clip_ = cache_->get(clip_index_);
    start_ = 0;
  } else {
    clip_index_ = cache_->first_good_from(next_random_clip());
    clip_ = cache_->get(clip_index_);
    start_ = static_cast<int>(rng_.randint(clip_->size()));
  }
}

const uint8_t* GreenScreenHook::frame(int agent_step, bool) {
  return clip_->frames[(start_ + agent_step) % clip_->size()].data();
}

}  // namespace hrssm::distract
