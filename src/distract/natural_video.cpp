#include "distract/natural_video.h"

#include "common/error.h"

namespace hrssm::distract {

NaturalVideoHook::NaturalVideoHook(BackgroundKey key, std::shared_ptr<ClipCache> cache, Playback playback,
                                   int total_frames, bool white_floor, uint64_t seed)
    : BackgroundCompositeHook(key, std::move(cache), seed), playback_(playback), white_floor_(white_floor) {
  if (playback_ == Playback::Stream) {
    build_bank(seed, total_frames);
    index_ = static_cast<int64_t>(rng_.randint(bank_.size()));
  }
}

void NaturalVideoHook::reseed(uint64_t seed) {
  BackgroundCompositeHook::reseed(seed);
  if (playback_ == Playback::Stream) index_ = static_cast<int64_t>(rng_.randint(bank_.size()));
}

std::optional<env::VisualStyle> NaturalVideoHook::episode_style(const env::VisualStyle&) {
  return env::VisualStyle::natural_video(white_floor_);
}

void NaturalVideoHook::build_bank(uint64_t seed, int total_frames) {
  if (total_frames <= 0) throw UsageError("video distraction: the frame bank size must be positive");
  Rng order_rng = Rng(seed).fork("bank-order");
  const int n = cache_->size();
  std::vector<int> order(n);
  while (static_cast<int>(bank_.size()) < total_frames) {
    for (int i = 0; i < n; ++i) order[i] = i;
    for (int i = n - 1; i > 0; --i) std::swap(order[i], order[order_rng.randint(i + 1)]);
    bool any = false;
    for (int i = 0; i < n && static_cast<int>(bank_.size()) < total_frames; ++i) {
      ClipPtr clip = cache_->get(order[i]);
      if (!clip) continue;
      any = true;
      for (const auto& f : clip->frames) {
        if (static_cast<int>(bank_.size()) >= total_frames) break;
        bank_.push_back(f);
      }
    }
    if (!any) cache_->first_good_from(0);  // throws the "nothing decodes" UsageError
  }
}

void NaturalVideoHook::start_episode() {
  if (playback_ != Playback::Episode) return;
  clip_ = cache_->get(cache_->first_good_from(next_random_clip()));
  start_ = static_cast<int>(rng_.randint(clip_->size()));
  obs_ = 0;
}

const uint8_t* NaturalVideoHook::frame(int, bool fresh) {
  if (!fresh && current_) return current_;
  if (playback_ == Playback::Episode) {
    current_ = clip_->frames[(start_ + obs_) % clip_->size()].data();
    ++obs_;
  } else {
    current_ = bank_[index_ % bank_.size()].data();
    ++index_;
  }
  return current_;
}

}  // namespace hrssm::distract
