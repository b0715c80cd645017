#include <gtest/gtest.h>

#include <set>

#include "distract/green_screen.h"
#include "distract/keying.h"
#include "distract/procedural_source.h"
#include "distract/still_images.h"
#include "env_fixtures.h"

namespace hrssm::distract {
namespace {

using testing::distracted_env;
using testing::render_config;

double keyed_fraction(const std::vector<uint8_t>& mask) {
  int n = 0;
  for (uint8_t m : mask) n += m;
  return static_cast<double>(n) / mask.size();
}

TEST(GreenScreen, StyleIsUniformGreen) {
  const env::VisualStyle base;
  const env::VisualStyle easy = green_screen_style(base, false), hard = green_screen_style(base, true);
  const env::Rgb green{0.2, 0.8, 0.2};
  EXPECT_EQ(easy.sky_rgb1, green);
  EXPECT_EQ(easy.sky_rgb2, green);
  EXPECT_EQ(easy.sky_mark, green);
  EXPECT_EQ(easy.grid_rgb1, base.grid_rgb1);
  EXPECT_EQ(hard.grid_rgb1, green);
  EXPECT_EQ(hard.grid_mark, green);
}

TEST(GreenScreen, HardKeysMoreThanEasyAndPlaysClipsInSequence) {
  DistractionSpec spec;
  spec.mode = "video_easy";
  auto easy = distracted_env("cartpole_swingup", spec, 2, render_config(false));
  spec.mode = "video_hard";
  auto hard = distracted_env("cartpole_swingup", spec, 2, render_config(false));
  easy->reset();
  hard->reset();
  auto* he = dynamic_cast<GreenScreenHook*>(easy->hook());
  auto* hh = dynamic_cast<GreenScreenHook*>(hard->hook());
  ASSERT_TRUE(he && hh);
  const double fe = keyed_fraction(he->last_mask()), fh = keyed_fraction(hh->last_mask());
  // Spec (2.2.2 reference renders): cartpole easy 0.66, hard 0.98.
  EXPECT_GT(fe, 0.4);
  EXPECT_LT(fe, 0.85);
  EXPECT_GT(fh, 0.9);
  EXPECT_EQ(hh->clip_index(), 1);  // incremented before use
  hard->reset();
  EXPECT_EQ(hh->clip_index(), 2);
}

TEST(GreenScreen, FrameFollowsTheAgentStep) {
  DistractionSpec spec;
  spec.mode = "video_hard";
  auto a = distracted_env("cartpole_swingup", spec, 5, render_config(false));
  // Same task seed, another distraction seed: sequence playback draws nothing at random.
  auto b = std::make_unique<env::Env>(env::make_task("cartpole_swingup"), render_config(false), 5);
  b->set_hook(make_distraction(spec, b->task(), 77));
  const std::vector<float> act(a->action_dim(), 0.f);
  EXPECT_EQ(a->reset().image, b->reset().image);
  EXPECT_EQ(a->step(act).image, b->step(act).image);
  const auto before = a->last().image;
  EXPECT_NE(a->step(act).image, before);
}

TEST(StillImages, ConstantWithinAnEpisodeNewAcrossEpisodes) {
  DistractionSpec spec;
  spec.mode = "images";
  auto env = distracted_env("cartpole_swingup", spec, 9);
  auto* hook = dynamic_cast<StillImagesHook*>(env->hook());
  ASSERT_NE(hook, nullptr);
  const std::vector<float> act(env->action_dim(), 0.f);
  std::set<int> chosen;
  for (int ep = 0; ep < 4; ++ep) {
    env->reset();
    chosen.insert(hook->image_index());
    const auto first = env->last().image;
    const auto mask = hook->last_mask();
    const auto& next = env->step(act).image;
    // Where both frames are background, the pixel is the same still image.
    for (size_t i = 0; i < mask.size(); ++i) {
      if (mask[i] && hook->last_mask()[i]) {
        ASSERT_EQ(first[3 * i], next[3 * i]);
      }
    }
  }
  EXPECT_GE(chosen.size(), 2u);
}

}  // namespace
}  // namespace hrssm::distract

namespace hrssm::distract {
namespace {

TEST(StillImages, NothingHappensBeforeTheFirstReset) {
  auto cache = std::make_shared<ClipCache>(std::make_shared<ProceduralSource>(0, 2, 1), FrameFormat{4, 4, false, 1},
                                           1 << 20);
  StillImagesHook hook(BackgroundKey(KeyRule::Blue, true), cache, 1);
  std::vector<uint8_t> rgb(4 * 4 * 3, 200);
  rgb[2] = 255;  // blue-dominant pixel 0
  const auto before = rgb;
  env::Physics none;
  hook.composite(none, rgb.data(), nullptr, 4, 4, 0);
  EXPECT_EQ(rgb, before);
}

}  // namespace
}  // namespace hrssm::distract
