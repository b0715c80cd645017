// Natural-video background (docs/tasks.md §5a; DBC-style distracted DMC), mode `video`.
//
// The model uses the natural-video materials (blue floor, orange decoration; grey floor for
// walker/cheetah/hopper). Background pixels, by the configured key, are replaced by the current
// frame (grey by default, written into all three channels). Playback:
//  - Stream (the reference): a bank of `total_frames` frames taken from the clips in an order
//    shuffled from the seed (reshuffled for every pass over the list), built once at
//    construction; a random start index; every new observation takes the next frame, across
//    episodes, wrapping around the bank.
//  - Episode: every episode plays a random clip from a random start (wrapping within the clip).
#pragma once

#include <vector>

#include "distract/background_composite.h"

namespace hrssm::distract {

enum class Playback { Stream, Episode, Sequence };

class NaturalVideoHook : public BackgroundCompositeHook {
 public:
  NaturalVideoHook(BackgroundKey key, std::shared_ptr<ClipCache> cache, Playback playback, int total_frames,
                   bool white_floor, uint64_t seed);

  void reseed(uint64_t seed) override;
  std::optional<env::VisualStyle> episode_style(const env::VisualStyle& base) override;

  int bank_size() const { return static_cast<int>(bank_.size()); }
  int64_t stream_index() const { return index_; }

 protected:
  void start_episode() override;
  const uint8_t* frame(int agent_step, bool fresh) override;

 private:
  void build_bank(uint64_t seed, int total_frames);

  Playback playback_;
  bool white_floor_;
  std::vector<std::vector<uint8_t>> bank_;  // stream playback
  int64_t index_ = 0;
  ClipPtr clip_;  // episode playback
  int start_ = 0;
  int64_t obs_ = 0;
  const uint8_t* current_ = nullptr;
};

}  // namespace hrssm::distract
