// The 200 DMC-GB colour presets (docs/tasks.md §Appendix A; DMC-GB env/data/color_{easy,hard}.pt).
//
// Each preset sets the floor checker colour (grid_rgb2 = grid_rgb1 + 0.1), the "self" material
// (alpha 1) and the skybox gradient top colour. The table is generated from the spec by
// tools/gen_color_presets.py, never typed by hand.
#pragma once

#include <array>

#include "env/visual_style.h"

namespace hrssm::distract {

constexpr int kNumColorPresets = 100;

struct ColorPreset {
  std::array<double, 3> grid_rgb1;
  std::array<double, 3> self_rgb;
  std::array<double, 3> skybox_rgb;
};

// index in [0, 100). hard selects the color_hard table.
const ColorPreset& color_preset(bool hard, int index);

// `base` with the preset applied: grid rgb1/rgb2, self rgba (alpha 1), sky rgb1. Everything else
// (edge marks, sky bottom and dots, other materials) stays as in `base`.
env::VisualStyle apply_color_preset(const env::VisualStyle& base, const ColorPreset& preset);

}  // namespace hrssm::distract
