#include <gtest/gtest.h>

#include <set>

#include "distract/color_presets.h"
#include "distract/dmcgb_color.h"
#include "distract/spec.h"
#include "env/env.h"

namespace hrssm::distract {
namespace {

void expect_rgb(const std::array<double, 3>& got, double r, double g, double b) {
  EXPECT_NEAR(got[0], r, 1e-8);
  EXPECT_NEAR(got[1], g, 1e-8);
  EXPECT_NEAR(got[2], b, 1e-8);
}

TEST(ColorPresets, MatchTheSpecTable) {
  const ColorPreset& e0 = color_preset(false, 0);
  expect_rgb(e0.grid_rgb1, 0.10916500, 0.11903745, 0.18573619);
  expect_rgb(e0.self_rgb, 0.74018287, 0.53282315, 0.47178415);
  expect_rgb(e0.skybox_rgb, 0.25139271, 0.58311220, 0.88217072);
  const ColorPreset& e99 = color_preset(false, 99);
  expect_rgb(e99.grid_rgb1, 0.14642090, 0.27994722, 0.23843977);
  expect_rgb(e99.skybox_rgb, 0.37287124, 0.77245111, 0.98434063);
  const ColorPreset& h0 = color_preset(true, 0);
  expect_rgb(h0.grid_rgb1, 0.0, 0.07169186, 0.03808111);
  expect_rgb(h0.self_rgb, 0.71527551, 0.27514659, 0.25032992);
  const ColorPreset& h99 = color_preset(true, 99);
  expect_rgb(h99.self_rgb, 0.54401470, 0.50143955, 0.23245645);
  expect_rgb(h99.skybox_rgb, 0.49467821, 0.20101877, 1.0);
}

TEST(ColorPresets, RangesOfTheSpec) {
  // Deviations from the defaults stated in docs/tasks.md §5b, and 56 clipped zeros in hard grid.
  const std::array<double, 3> grid{.1, .2, .3}, self{.7, .5, .3}, sky{.4, .6, .8};
  struct Range { double lo, hi; };
  const Range easy[3] = {{-0.25, 0.32}, {-0.28, 0.26}, {-0.36, 0.32}};
  const Range hard[3] = {{-0.30, 0.54}, {-0.50, 0.46}, {-0.49, 0.56}};
  int hard_grid_zeros = 0;
  for (int h = 0; h < 2; ++h)
    for (int i = 0; i < kNumColorPresets; ++i) {
      const ColorPreset& p = color_preset(h, i);
      const Range* r = h ? hard : easy;
      for (int c = 0; c < 3; ++c) {
        EXPECT_GE(p.grid_rgb1[c] - grid[c], r[0].lo - 0.006);
        EXPECT_LE(p.grid_rgb1[c] - grid[c], r[0].hi + 0.006);
        EXPECT_GE(p.self_rgb[c] - self[c], r[1].lo - 0.006);
        EXPECT_LE(p.self_rgb[c] - self[c], r[1].hi + 0.006);
        EXPECT_GE(p.skybox_rgb[c] - sky[c], r[2].lo - 0.006);
        EXPECT_LE(p.skybox_rgb[c] - sky[c], r[2].hi + 0.006);
        for (double v : {p.grid_rgb1[c], p.self_rgb[c], p.skybox_rgb[c]}) {
          EXPECT_GE(v, 0.0);
          EXPECT_LE(v, 1.0);
        }
        if (h && p.grid_rgb1[c] == 0.0) ++hard_grid_zeros;
      }
    }
  EXPECT_EQ(hard_grid_zeros, 56);
}

TEST(ColorPresets, ApplyChangesOnlyThePresetKeys) {
  const env::VisualStyle base = env::VisualStyle::standard();
  const env::VisualStyle s = apply_color_preset(base, color_preset(true, 3));
  expect_rgb({s.grid_rgb1[0], s.grid_rgb1[1], s.grid_rgb1[2]}, 0.0, 0.30118016, 0.0);
  expect_rgb({s.grid_rgb2[0], s.grid_rgb2[1], s.grid_rgb2[2]}, 0.1, 0.40118016, 0.1);
  expect_rgb({s.self_rgba[0], s.self_rgba[1], s.self_rgba[2]}, 0.77646458, 0.23639134, 0.38519767);
  EXPECT_EQ(s.self_rgba[3], 1.0);
  expect_rgb({s.sky_rgb1[0], s.sky_rgb1[1], s.sky_rgb1[2]}, 0.71513883, 0.81905541, 1.0);
  EXPECT_EQ(s.sky_rgb2, base.sky_rgb2);
  EXPECT_EQ(s.sky_mark, base.sky_mark);
  EXPECT_EQ(s.grid_mark, base.grid_mark);
  EXPECT_EQ(s.decoration_rgba, base.decoration_rgba);
}

TEST(ColorPresets, EnvGetsANewPresetEachEpisode) {
  env::EnvConfig cfg;
  cfg.render = false;
  env::Env env(env::make_task("cartpole_swingup"), cfg, 7);
  DistractionSpec spec;
  spec.mode = "color_hard";
  env.set_hook(make_distraction(spec, env.task(), 7));
  auto* hook = dynamic_cast<DmcgbColorHook*>(env.hook());
  ASSERT_NE(hook, nullptr);
  std::set<int> seen;
  for (int ep = 0; ep < 6; ++ep) {
    env.reset();
    const int idx = hook->preset_index();
    ASSERT_GE(idx, 0);
    ASSERT_LT(idx, kNumColorPresets);
    seen.insert(idx);
    const mjModel* m = env.physics().m;
    const int self = mj_name2id(m, mjOBJ_MATERIAL, "self");
    const ColorPreset& p = color_preset(true, idx);
    for (int c = 0; c < 3; ++c) EXPECT_FLOAT_EQ(m->mat_rgba[4 * self + c], static_cast<float>(p.self_rgb[c]));
  }
  EXPECT_GE(seen.size(), 4u);  // 6 draws from 100 presets
}

TEST(ColorPresets, SameSeedSamePresets) {
  DmcgbColorHook a(false, 11), b(false, 11), c(false, 12);
  const env::VisualStyle base;
  int differ = 0;
  for (int i = 0; i < 10; ++i) {
    a.episode_style(base);
    b.episode_style(base);
    c.episode_style(base);
    EXPECT_EQ(a.preset_index(), b.preset_index());
    differ += a.preset_index() != c.preset_index();
  }
  EXPECT_GT(differ, 0);
}

}  // namespace
}  // namespace hrssm::distract
