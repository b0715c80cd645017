#include "distract/dcs_background.h"

#include <cstring>
#include <string>

#include "common/error.h"
#include "render/renderer.h"

namespace hrssm::distract {

DcsBackgroundHook::DcsBackgroundHook(std::shared_ptr<ClipCache> cache, int num_clips, double floor_alpha,
                                     uint64_t seed)
    : cache_(std::move(cache)), floor_alpha_(floor_alpha), rng_(seed) {
  num_clips_ = num_clips <= 0 || num_clips > cache_->size() ? cache_->size() : num_clips;
}

void DcsBackgroundHook::reseed(uint64_t seed) {
  rng_.reseed(seed);
  pending_ = -1;
}

void DcsBackgroundHook::on_reset(env::Physics& p) {
  mjModel* m = p.m;
  const int grid = mj_name2id(m, mjOBJ_MATERIAL, "grid");
  if (grid >= 0) m->mat_rgba[4 * grid + 3] = static_cast<float>(floor_alpha_);

  const int current = pending_ >= 0 ? pending_ : static_cast<int>(rng_.randint(num_clips_));
  pending_ = static_cast<int>(rng_.randint(num_clips_));
  cache_->prefetch(pending_);
  clip_index_ = cache_->first_good_from(current, num_clips_);
  clip_ = cache_->get(clip_index_);
  index_ = static_cast<int>(rng_.randint(clip_->size()));
  direction_ = rng_.uniform() < 0.5 ? -1 : 1;
}

void DcsBackgroundHook::on_control_step(env::Physics&, int count) {
  if (count % 2 != 0 || !clip_) return;
  index_ += direction_;
  if (index_ <= 0) {
    index_ = 0;
    direction_ = 1;
  } else if (index_ >= clip_->size()) {
    index_ = clip_->size() - 1;
    direction_ = -1;
  }
}

void DcsBackgroundHook::before_render(env::Physics& p, render::SceneRenderer& renderer) {
  if (!clip_) return;  // rendered before the first reset
  const std::vector<uint8_t>& frame = clip_->frames[index_];
  if (clip_ == uploaded_clip_ && index_ == uploaded_index_ && &renderer == uploaded_renderer_ && p.m == uploaded_model_) return;
  mjModel* m = p.m;
  if (m->ntex < 1 || m->tex_type[0] != mjTEXTURE_SKYBOX)
    throw UsageError("distracting_cs background: texture 0 of the task is not a skybox");
  const int side = clip_->width;
  const int64_t room = static_cast<int64_t>(m->ntexdata) - m->tex_adr[0];
  if (clip_->height != side || static_cast<int64_t>(side) * side * 3 > room)
    throw UsageError("distracting_cs background: sky frames of " + std::to_string(side) +
                     " px do not fit the skybox texture");
  // Square texture: MuJoCo's cube upload then repeats the one image on all six faces.
  m->tex_width[0] = side;
  m->tex_height[0] = side;
  std::memcpy(m->tex_rgb + m->tex_adr[0], frame.data(), frame.size());
  renderer.upload_texture(m, 0);
  uploaded_clip_ = clip_;
  uploaded_index_ = index_;
  uploaded_renderer_ = &renderer;
  uploaded_model_ = m;
}

}  // namespace hrssm::distract
