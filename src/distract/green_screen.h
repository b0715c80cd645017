// DMC-GB video_easy / video_hard (docs/tasks.md §5b): green-screen video backgrounds.
//
// The model takes a uniform green sky (0.2, 0.8, 0.2) at the first reset; video_hard also
// turns the floor grid green, so the floor is keyed out too. Pixels matching the green HSV key
// (or, with key=segmentation, the sky and for video_hard the floor) are replaced by the colour
// video frame at the same position. Playback (reference, Sequence): episode k plays clip k mod n
// (the first episode clip 1), frame = agent steps since reset mod clip length. Episode playback:
// a random clip and random start per episode.
#pragma once

#include "distract/natural_video.h"

namespace hrssm::distract {

class GreenScreenHook : public BackgroundCompositeHook {
 public:
  GreenScreenHook(BackgroundKey key, std::shared_ptr<ClipCache> cache, bool hard, Playback playback,
                  uint64_t seed);

  void reseed(uint64_t seed) override;
  std::optional<env::VisualStyle> episode_style(const env::VisualStyle& base) override;

  int clip_index() const { return clip_index_; }

 protected:
  void start_episode() override;
  const uint8_t* frame(int agent_step, bool fresh) override;

 private:
  bool hard_;
  Playback playback_;
  int sequence_ = 0;  // incremented before use, as the reference
  int clip_index_ = -1;
  ClipPtr clip_;
  int start_ = 0;
};

// The green-screen style of video_easy (sky) and video_hard (sky and floor).
env::VisualStyle green_screen_style(const env::VisualStyle& base, bool hard);

}  // namespace hrssm::distract
