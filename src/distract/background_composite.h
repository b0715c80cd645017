// Shared machinery of the modes that replace background pixels of the rendered frame by a
// frame of a background clip (video, video_easy/hard, images): the key, the clip cache and the
// per-episode choice of the next clip (drawn one episode ahead so it can be prefetched).
#pragma once

#include <memory>
#include <vector>

#include "common/rng.h"
#include "distract/frame_source.h"
#include "distract/keying.h"
#include "env/visual_hook.h"

namespace hrssm::distract {

class BackgroundCompositeHook : public env::VisualHook {
 public:
  BackgroundCompositeHook(BackgroundKey key, std::shared_ptr<ClipCache> cache, uint64_t seed);

  void reseed(uint64_t seed) override;
  bool wants_segmentation() const override { return key_.needs_segmentation(); }
  void on_reset(env::Physics& p) override;
  void composite(const env::Physics& p, uint8_t* rgb, const int32_t* seg, int width, int height,
                 int agent_step) override;

  // The mask of the last composite (tests).
  const std::vector<uint8_t>& last_mask() const { return mask_; }

 protected:
  // Called at each reset (after the episode counter moved on).
  virtual void start_episode() = 0;
  // The background frame for this observation; `fresh` is true once per new observation (the
  // first render after a reset or a step), false when the same state is rendered again.
  virtual const uint8_t* frame(int agent_step, bool fresh) = 0;
  // Rejects frames of another size than the observation's.
  void check_size(int width, int height) const;

  // Random clip choice with one-episode lookahead: next_random_clip() returns the clip drawn for
  // this episode and prefetches the one drawn for the next.
  int next_random_clip();

  BackgroundKey key_;
  std::shared_ptr<ClipCache> cache_;
  Rng rng_;
  int channels_;

 private:
  int pending_clip_ = -1;
  int64_t episode_ = -1;
  int64_t last_episode_ = -2;
  int last_step_ = -1;
  std::vector<uint8_t> mask_;
};

}  // namespace hrssm::distract
