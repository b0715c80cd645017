// Restyling a compiled model in place (env/restyle.h) against fresh compiles of the same style.
#include <gtest/gtest.h>

#include <cstring>
#include <memory>

#include "distract/color_presets.h"
#include "distract/dmcgb_color.h"
#include "distract/env_fixtures.h"
#include "env/env.h"
#include "env/restyle.h"

namespace hrssm::distract {
namespace {

struct ModelDeleter {
  void operator()(mjModel* m) const { mj_deleteModel(m); }
};
using ModelPtr = std::unique_ptr<mjModel, ModelDeleter>;

ModelPtr compile(const std::string& task, const env::VisualStyle& style) {
  return ModelPtr(env::compile_mjcf(env::make_task(task)->mjcf(style)));
}

// Every texture byte and material colour equal (the only fields a style sets).
void expect_same_look(const mjModel* got, const mjModel* want, const std::string& what) {
  ASSERT_EQ(got->ntexdata, want->ntexdata) << what;
  ASSERT_EQ(got->nmat, want->nmat) << what;
  int64_t differing = 0;
  for (int i = 0; i < got->ntexdata; ++i) differing += got->tex_rgb[i] != want->tex_rgb[i];
  EXPECT_EQ(differing, 0) << what << ": texture bytes differ";
  for (int i = 0; i < 4 * got->nmat; ++i) EXPECT_EQ(got->mat_rgba[i], want->mat_rgba[i]) << what << " mat_rgba[" << i << "]";
}

TEST(Restyle, DmcgbPresetsMatchAFreshCompile) {
  const env::VisualStyle base = env::VisualStyle::standard();
  ModelPtr m = compile("cartpole_swingup", base);
  const ModelPtr original(mj_copyModel(nullptr, m.get()));
  env::VisualStyle current = base;
  // Brightest floors of each table (easy 79, hard 23), a sky channel at exactly 1 (hard 3).
  const std::vector<std::pair<bool, int>> presets = {
      {false, 0}, {false, 79}, {true, 3}, {true, 23}, {true, 57}};
  ASSERT_EQ(color_preset(true, 3).skybox_rgb[2], 1.0);
  for (const auto& [hard, idx] : presets) {
    const env::VisualStyle style = apply_color_preset(base, color_preset(hard, idx));
    const auto changed = env::restyle_model(m.get(), current, style);
    ASSERT_TRUE(changed.has_value());
    // Skybox (texture 0) and floor (texture 1) both change with a preset.
    EXPECT_EQ(*changed, (std::vector<int>{0, 1}));
    const ModelPtr fresh = compile("cartpole_swingup", style);
    expect_same_look(m.get(), fresh.get(), (hard ? "color_hard " : "color_easy ") + std::to_string(idx));
    current = style;
  }
  // And back to the standard look.
  ASSERT_TRUE(env::restyle_model(m.get(), current, base).has_value());
  expect_same_look(m.get(), original.get(), "back to standard");
}

TEST(Restyle, DotColourAndDecorationChangesMatchAFreshCompile) {
  // The natural-video variant turns the sky dots black and recolours floor and decoration.
  for (bool white_floor : {false, true}) {
    ModelPtr m = compile("walker_walk", env::VisualStyle::standard());
    const env::VisualStyle style = env::VisualStyle::natural_video(white_floor);
    ASSERT_TRUE(env::restyle_model(m.get(), env::VisualStyle::standard(), style).has_value());
    const ModelPtr fresh = compile("walker_walk", style);
    expect_same_look(m.get(), fresh.get(), white_floor ? "white floor" : "blue floor");
  }
}

TEST(Restyle, MaterialOnlyChangeUploadsNoTexture) {
  ModelPtr m = compile("cartpole_balance", env::VisualStyle::standard());
  env::VisualStyle style;
  style.self_rgba = {0.1, 0.9, 0.2, 1.0};
  const auto changed = env::restyle_model(m.get(), env::VisualStyle::standard(), style);
  ASSERT_TRUE(changed.has_value());
  EXPECT_TRUE(changed->empty());
  const int self = mj_name2id(m.get(), mjOBJ_MATERIAL, "self");
  EXPECT_FLOAT_EQ(m->mat_rgba[4 * self + 1], 0.9f);
}

TEST(Restyle, RefusesModelsWithoutTheCommonAssets) {
  ModelPtr m(env::compile_mjcf(
      "<mujoco><worldbody><geom type='sphere' size='1'/></worldbody></mujoco>"));
  env::VisualStyle style;
  style.sky_rgb1 = {1, 0, 0};
  EXPECT_FALSE(env::restyle_model(m.get(), env::VisualStyle::standard(), style).has_value());
}

TEST(Restyle, RefusesAModelOfAnotherStyle) {
  // The sky dots are found by comparing the model with the gradient of `from`; a model compiled
  // in some other sky must be refused and left as it was. (Run on a width of its own so that
  // the dots other tests found are not reused.)
  const char* xml = R"(<mujoco><asset>
    <texture name="skybox" type="skybox" builtin="gradient" rgb1="0.9 0.1 0.1" rgb2="0 0 0"
             width="64" height="64" mark="random" markrgb="1 1 1"/>
    <texture name="grid" type="2d" builtin="checker" rgb1=".1 .2 .3" rgb2=".2 .3 .4"
             width="30" height="30" mark="edge" markrgb=".2 .3 .4"/>
    <material name="self" rgba=".7 .5 .3 1"/><material name="decoration" rgba=".3 .5 .7 1"/>
  </asset><worldbody><geom type="sphere" size="1"/></worldbody></mujoco>)";
  ModelPtr m(env::compile_mjcf(xml));
  const ModelPtr before(mj_copyModel(nullptr, m.get()));
  env::VisualStyle to;
  to.sky_rgb1 = {0.2, 0.2, 0.2};
  EXPECT_FALSE(env::restyle_model(m.get(), env::VisualStyle::standard(), to).has_value());
  expect_same_look(m.get(), before.get(), "untouched");
}

// The Env restyles in place at a DMC-GB reset and re-uploads the textures: its frames equal
// those of an env compiled in the drawn preset from the start.
TEST(Restyle, ColorHardEnvRendersLikeAnEnvBuiltInThePreset) {
  env::EnvConfig cfg = testing::render_config(/*segmentation=*/false);
  DistractionSpec spec;
  spec.mode = "color_hard";
  auto distracted = testing::distracted_env("cartpole_swingup", spec, 5, cfg);
  auto* hook = dynamic_cast<DmcgbColorHook*>(distracted->hook());
  ASSERT_NE(hook, nullptr);
  int previous = -1;
  for (uint64_t seed : {21u, 22u, 23u}) {
    const std::vector<uint8_t> got = distracted->reset(seed).image;
    const int idx = hook->preset_index();
    if (previous >= 0 && idx == previous) continue;  // same preset twice: nothing restyled
    previous = idx;
    env::EnvConfig clean = cfg;
    clean.style = apply_color_preset(env::VisualStyle::standard(), color_preset(true, idx));
    env::Env reference(env::make_task("cartpole_swingup"), clean, 5);
    const std::vector<uint8_t> want = reference.reset(seed).image;
    ASSERT_EQ(got.size(), want.size());
    int differing = 0;
    for (size_t i = 0; i < got.size(); ++i) differing += got[i] != want[i];
    EXPECT_EQ(differing, 0) << "seed " << seed << ", preset " << idx;
  }
  EXPECT_EQ(distracted->model_builds(), 1);  // every preset change was an in-place restyle
}

}  // namespace
}  // namespace hrssm::distract
