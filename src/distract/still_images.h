// Still-image backgrounds (mode `images`; the paper's realistic-scene setting): every episode a
// random image of the source replaces the background pixels (by the key) for the whole episode.
// Videos in the source count as their first frame.
#pragma once

#include "distract/background_composite.h"

namespace hrssm::distract {

class StillImagesHook : public BackgroundCompositeHook {
 public:
  StillImagesHook(BackgroundKey key, std::shared_ptr<ClipCache> cache, uint64_t seed)
      : BackgroundCompositeHook(key, std::move(cache), seed) {}

  int image_index() const { return index_; }

 protected:
  void start_episode() override;
  const uint8_t* frame(int agent_step, bool fresh) override { return clip_->frames[0].data(); }

 private:
  int index_ = -1;
  ClipPtr clip_;
};

}  // namespace hrssm::distract
