#include "distract/dmcgb_color.h"

#include "distract/color_presets.h"

namespace hrssm::distract {

env::VisualStyle apply_color_preset(const env::VisualStyle& base, const ColorPreset& p) {
  env::VisualStyle s = base;
  for (int c = 0; c < 3; ++c) {
    s.grid_rgb1[c] = p.grid_rgb1[c];
    s.grid_rgb2[c] = p.grid_rgb1[c] + 0.1;  // as stored in the .pt files (not clipped)
    s.self_rgba[c] = p.self_rgb[c];
    s.sky_rgb1[c] = p.skybox_rgb[c];
  }
  s.self_rgba[3] = 1.0;
  return s;
}

DmcgbColorHook::DmcgbColorHook(bool hard, uint64_t seed) : hard_(hard), rng_(seed) {}

void DmcgbColorHook::reseed(uint64_t seed) {
  rng_.reseed(seed);
  index_ = -1;
}

std::optional<env::VisualStyle> DmcgbColorHook::episode_style(const env::VisualStyle& base) {
  index_ = static_cast<int>(rng_.randint(kNumColorPresets));
  return apply_color_preset(base, color_preset(hard_, index_));
}

}  // namespace hrssm::distract
