// VisualStyle: the colours of the assets every task shares (skybox, floor grid, materials).
//
// Tasks write their MJCF with common_assets_xml(style) for the <visual> and <asset> blocks, so
// the distraction layer can give a model another style (DMC-GB colour presets, green screen, the
// natural-video material variant) without touching the task: env/restyle.h rewrites a compiled
// model in place, exactly as recompiling common_assets_xml(style) would.
#pragma once

#include <array>
#include <string>

namespace hrssm::env {

using Rgb = std::array<double, 3>;
using Rgba = std::array<double, 4>;

struct VisualStyle {
  // Skybox: builtin gradient, 800x800 per face, random marks (fraction 0.01).
  Rgb sky_rgb1{0.4, 0.6, 0.8};
  Rgb sky_rgb2{0.0, 0.0, 0.0};
  Rgb sky_mark{1.0, 1.0, 1.0};
  // Floor grid: builtin checker 300x300 with edge marks.
  Rgb grid_rgb1{0.1, 0.2, 0.3};
  Rgb grid_rgb2{0.2, 0.3, 0.4};
  Rgb grid_mark{0.2, 0.3, 0.4};
  // Materials that vary between variants.
  Rgba self_rgba{0.7, 0.5, 0.3, 1.0};
  Rgba decoration_rgba{0.3, 0.5, 0.7, 1.0};

  static VisualStyle standard() { return {}; }
  // local_dm_control_suite materials of the natural-video mode (docs/tasks.md §5a):
  // white_floor=true for walker/cheetah/hopper (grey floor), else the strongly blue floor.
  static VisualStyle natural_video(bool white_floor);

  bool operator==(const VisualStyle& o) const;
  bool operator!=(const VisualStyle& o) const { return !(*this == o); }
};

// The <visual> block (headlight, znear, shadowsize) and the <asset> block with, in this order,
// texture 0 = skybox, texture 1 = grid, and the 13 materials of docs/tasks.md §1.4 (ids 0..12:
// grid self self_default self_highlight effector effector_default effector_highlight
// decoration eye target target_default target_highlight site).
std::string common_assets_xml(const VisualStyle& style);

// How common_assets_xml writes one colour component (9 significant digits). MuJoCo compiles
// the value parsed back from this text, which env/restyle.h must reproduce.
std::string colour_text(double v);

}  // namespace hrssm::env
