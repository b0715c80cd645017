// Distracting Control Suite background (docs/tasks.md §5c "Background").
//
// The skybox texture (texture 0) is turned into one square image shown on all six cube faces
// (tex_height = tex_width, as the reference does) and its bytes are overwritten by the frames of
// a video, re-uploaded whenever the frame changes. Per episode: a random clip among the first
// `num_clips` of the source, a random start frame and direction; every 2nd control step the
// index moves one frame, bouncing at both ends. The floor (material "grid") gets the task's
// DcsTraits::floor_alpha at every reset.
#pragma once

#include <memory>

#include "common/rng.h"
#include "distract/frame_source.h"
#include "env/visual_hook.h"

namespace hrssm::distract {

class DcsBackgroundHook : public env::VisualHook {
 public:
  // cache: colour frames at sky x sky pixels (sky <= the compiled skybox width).
  DcsBackgroundHook(std::shared_ptr<ClipCache> cache, int num_clips, double floor_alpha, uint64_t seed);

  void reseed(uint64_t seed) override;
  void on_reset(env::Physics& p) override;
  void on_control_step(env::Physics& p, int count) override;
  void before_render(env::Physics& p, render::SceneRenderer& renderer) override;

  int clip_index() const { return clip_index_; }
  int frame_index() const { return index_; }
  int direction() const { return direction_; }

 private:
  std::shared_ptr<ClipCache> cache_;
  int num_clips_;
  double floor_alpha_;
  Rng rng_;
  int pending_ = -1;
  int clip_index_ = -1;
  ClipPtr clip_;
  int index_ = 0, direction_ = 1;
  ClipPtr uploaded_clip_;
  int uploaded_index_ = -1;
  const void* uploaded_renderer_ = nullptr;
  const mjModel* uploaded_model_ = nullptr;
};

}  // namespace hrssm::distract
