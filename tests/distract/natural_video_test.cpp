#include <gtest/gtest.h>

#include "distract/keying.h"
#include "distract/natural_video.h"
#include "env_fixtures.h"
#include "test_util.h"
#include "support/media.h"

namespace hrssm::distract {
namespace {

using testing::actions;
using testing::distracted_env;
using testing::fraction_changed;
using testing::render_config;

// The clean twin of a natural-video env: the same materials (blue floor, orange decoration).
std::unique_ptr<env::Env> clean_twin(const std::string& task, uint64_t seed, bool white_floor) {
  env::EnvConfig cfg = render_config();
  cfg.style = env::VisualStyle::natural_video(white_floor);
  return std::make_unique<env::Env>(env::make_task(task), cfg, seed);
}

TEST(NaturalVideo, BackgroundMovesAgentPixelsStayExact) {
  DistractionSpec spec;
  spec.mode = "video";
  auto env = distracted_env("cartpole_swingup", spec, 3);
  auto clean = clean_twin("cartpole_swingup", 3, false);
  auto* hook = dynamic_cast<NaturalVideoHook*>(env->hook());
  ASSERT_NE(hook, nullptr);
  EXPECT_EQ(hook->bank_size(), 1000);
  env->reset();
  clean->reset();
  std::vector<uint8_t> prev = env->last().image;
  const auto acts = actions(env->action_dim(), 8, 5);
  int background_pixels = 0;
  for (const auto& a : acts) {
    const auto& ts = env->step(a);
    const auto& ref = clean->step(a);
    const auto& mask = hook->last_mask();
    ASSERT_EQ(mask.size(), 64u * 64);
    // Agent (non-background) pixels are exactly the clean render; background is grey video.
    for (size_t i = 0; i < mask.size(); ++i) {
      if (!mask[i]) {
        ASSERT_EQ(ts.image[3 * i], ref.image[3 * i]) << i;
        ASSERT_EQ(ts.image[3 * i + 1], ref.image[3 * i + 1]) << i;
        ASSERT_EQ(ts.image[3 * i + 2], ref.image[3 * i + 2]) << i;
      } else {
        ++background_pixels;
        ASSERT_EQ(ts.image[3 * i], ts.image[3 * i + 1]);
        ASSERT_EQ(ts.image[3 * i], ts.image[3 * i + 2]);
      }
    }
    EXPECT_GT(fraction_changed(prev, ts.image, mask, true), 0.2);
    prev = ts.image;
  }
  EXPECT_GT(background_pixels, 8 * 64 * 64 / 2);  // cartpole is mostly sky and floor
}

TEST(NaturalVideo, StreamContinuesAcrossEpisodes) {
  DistractionSpec spec;
  spec.mode = "video";
  spec.total_frames = 50;
  env::EnvConfig cfg = render_config();
  cfg.time_limit_steps = 6;  // 3 agent steps per episode
  auto env = distracted_env("cartpole_swingup", spec, 4, cfg);
  auto* hook = dynamic_cast<NaturalVideoHook*>(env->hook());
  env->reset();
  const int64_t start = hook->stream_index();
  const std::vector<float> a(env->action_dim(), 0.f);
  for (int i = 0; i < 7; ++i) env->step(a);  // 3 steps, reset, 3 steps: 8 observations in all
  EXPECT_EQ(hook->stream_index(), start + 7);
  env->render_now();  // re-rendering the same state does not advance the stream
  EXPECT_EQ(hook->stream_index(), start + 7);
}

TEST(NaturalVideo, SameSeedSameFrames) {
  DistractionSpec spec;
  spec.mode = "video";
  spec.playback = "episode";
  auto a = distracted_env("cartpole_swingup", spec, 21);
  auto b = distracted_env("cartpole_swingup", spec, 21);
  auto c = distracted_env("cartpole_swingup", spec, 22);
  a->reset();
  b->reset();
  c->reset();
  const auto acts = actions(a->action_dim(), 5, 1);
  bool differs = a->last().image != c->last().image;
  for (const auto& act : acts) {
    EXPECT_EQ(a->step(act).image, b->step(act).image);
    differs |= a->last().image != c->step(act).image;
  }
  EXPECT_TRUE(differs);
  // Env::reset(seed) reproduces an episode exactly.
  const auto first = a->reset(99).image;
  a->step(acts[0]);
  EXPECT_EQ(a->reset(99).image, first);
}

TEST(NaturalVideo, BlueKeyReplacesExactlyTheBluePixels) {
  DistractionSpec spec;
  spec.mode = "video";
  spec.key = "blue";
  spec.color = true;
  auto env = distracted_env("walker_walk", spec, 8, render_config(false));
  auto clean = clean_twin("walker_walk", 8, true);
  const auto& img = env->reset().image;
  const auto& ref = clean->reset().image;
  int keyed = 0;
  for (int i = 0; i < 64 * 64; ++i) {
    const bool bg = blue_key(ref[3 * i], ref[3 * i + 1], ref[3 * i + 2]);
    keyed += bg;
    if (!bg) {
      ASSERT_EQ(img[3 * i], ref[3 * i]);
      ASSERT_EQ(img[3 * i + 1], ref[3 * i + 1]);
      ASSERT_EQ(img[3 * i + 2], ref[3 * i + 2]);
    }
  }
  // The grey floor of walker survives; the sky is keyed (spec: about 0.58 of the image).
  EXPECT_GT(keyed, 64 * 64 * 3 / 10);
  EXPECT_LT(keyed, 64 * 64 * 9 / 10);
}

TEST(NaturalVideo, FileSourceTrainEvalSplit) {
  HRSSM_SKIP_WITHOUT_MEDIA();
  testing::ScratchDir a("train"), b("eval");
  testing::write_video(a.file("v.mp4"), 32, 32, 10, 1);
  testing::write_video(b.file("w.mp4"), 32, 32, 10, 6);
  DistractionSpec train;
  train.mode = "video";
  train.source = a.str();
  train.playback = "episode";
  const DistractionSpec eval = eval_spec(train, "", b.str());
  auto te = distracted_env("cartpole_swingup", train, 1);
  auto ee = distracted_env("cartpole_swingup", eval, 1);
  const auto& ti = te->reset().image;
  const auto& ei = ee->reset().image;
  // Pixel 0 (top-left: sky) shows the grey of each source's flat colour (seeds 1 and 6).
  EXPECT_NE(ti[0], ei[0]);
  EXPECT_EQ(ti[0], ti[1]);
}

}  // namespace
}  // namespace hrssm::distract
