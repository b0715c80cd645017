// Saliency over an episode (train/saliency.h) on a small untrained agent: the episode is the
// one evaluation plays, every observation gets a map and a PNG, no parameter moves or gets a
// gradient, and a head that ignores its input gives all-zero maps.
#include <gtest/gtest.h>
#include <torch/torch.h>

#include <filesystem>

#include "agent/agent.h"
#include "common/config.h"
#include "common/error.h"
#include "io/image.h"
#include "support/cartpole_pool.h"
#include "train/evaluate.h"
#include "train/saliency.h"
#include "support/media.h"
#include "support/scratch_files.h"

namespace hrssm::train {
namespace {

namespace fs = std::filesystem;

Config saliency_config() {
  return Config::load({"debug"}, {"size=[16, 16]", "task=cartpole_balance", "tensorboard=false", "time_limit=40"});
}

// Gives a zero-initialised output layer random weights, so the head reads its input.
void randomise(torch::nn::Module& head) {
  torch::NoGradGuard no_grad;
  for (auto& p : head.parameters()) p.normal_(0.0, 0.5);
}

class SaliencyTest : public ::testing::Test {
 protected:
  SaliencyOptions options(SaliencyTarget target) const {
    SaliencyOptions o;
    o.target = target;
    o.out_dir = tmp_.file("maps");
    o.scale = 2;
    o.progress = false;
    return o;
  }

  test_support::ScratchDir tmp_;
};

TEST(SaliencyTargets, NamesAndBadNames) {
  EXPECT_EQ(parse_saliency_target("reward"), SaliencyTarget::kReward);
  EXPECT_EQ(parse_saliency_target("value"), SaliencyTarget::kValue);
  EXPECT_EQ(saliency_target_name(SaliencyTarget::kValue), "value");
  try {
    parse_saliency_target("q");
    FAIL() << "no UsageError";
  } catch (const UsageError& e) {
    EXPECT_NE(std::string(e.what()).find("'q'"), std::string::npos) << e.what();
  }
}

TEST(SaliencyOverlay, JetColoursAndBlend) {
  const torch::Tensor c = jet_colormap(torch::tensor({0.0f, 0.25f, 0.5f, 0.75f, 1.0f, 2.0f}));
  const torch::Tensor expected = torch::tensor({0.0f, 0.0f, 0.5f, 0.0f, 0.5f, 1.0f, 0.5f, 1.0f, 0.5f,  //
                                                1.0f, 0.5f, 0.0f, 0.5f, 0.0f, 0.0f, 0.5f, 0.0f, 0.0f})
                                     .view({6, 3});
  EXPECT_TRUE(torch::allclose(c, expected)) << c;

  // A 2x2 grey frame (100), map 0 at (0,0) and 1 elsewhere, alpha 0.5, scale 2:
  // (0,0) -> 50, 50, round(50 + 63.75) = 114; map 1 -> round(50 + 63.75) = 114, 50, 50.
  const torch::Tensor image = torch::full({2, 2, 3}, 100, torch::kUInt8);
  const torch::Tensor map = torch::tensor({0.0f, 1.0f, 1.0f, 1.0f}).view({2, 2});
  const torch::Tensor out = heat_overlay(image, map, 2, 0.5);
  ASSERT_EQ(out.sizes(), (std::vector<int64_t>{4, 4, 3}));
  ASSERT_EQ(out.scalar_type(), torch::kUInt8);
  const torch::Tensor cold = torch::tensor({50, 50, 114}, torch::kUInt8);
  const torch::Tensor hot = torch::tensor({114, 50, 50}, torch::kUInt8);
  for (int y = 0; y < 2; ++y)
    for (int x = 0; x < 2; ++x) {
      EXPECT_TRUE(torch::equal(out[y][x], cold)) << y << "," << x << ": " << out[y][x];
      EXPECT_TRUE(torch::equal(out[y][x + 2], hot));
      EXPECT_TRUE(torch::equal(out[y + 2][x + 2], hot));
    }
  EXPECT_TRUE(torch::equal(heat_overlay(image, map, 1, 0.0), image));
}

TEST_F(SaliencyTest, AnEpisodeAsEvaluationPlaysItWithAMapPerFrame) {
  HRSSM_SKIP_WITHOUT_MEDIA();
  const Config c = saliency_config();
  auto pool = test_support::cartpole_pool(c, 5);
  auto agent = agent::make_agent(c, pool->action_dim(), torch::kCPU);
  randomise(*agent->world_model().reward);
  std::vector<torch::Tensor> before;
  for (const auto& p : agent->world_model().parameters()) before.push_back(p.detach().clone());

  torch::manual_seed(21);  // the posterior is sampled: both runs draw the same latents
  const SaliencyResult r = render_saliency(*agent, *pool, options(SaliencyTarget::kReward));
  auto eval_pool = test_support::cartpole_pool(c, 5);
  torch::manual_seed(21);
  EvalOptions eo;
  eo.episodes = 1;
  const EvalResult eval = evaluate(*agent, *eval_pool, eo);

  const int64_t steps = c.get<int>("time_limit") / c.get<int>("action_repeat");
  ASSERT_EQ(r.lengths, std::vector<int64_t>{steps});
  EXPECT_EQ(eval.lengths, r.lengths);
  EXPECT_DOUBLE_EQ(r.returns.at(0), eval.returns.at(0));  // same actions, so the same episode
  EXPECT_EQ(r.frames, steps + 1);
  ASSERT_EQ(static_cast<int64_t>(r.pngs.size()), steps + 1);
  EXPECT_EQ(r.pngs.front(), tmp_.file("maps/frame_0000.png"));
  // A head with random weights reads the image: most maps are not zero. (Some may be: where
  // every channel's weighted activation sum is negative, the ReLU leaves nothing.)
  EXPECT_LT(r.zero_maps, r.frames / 2);
  for (const auto& png : {r.pngs.front(), r.pngs.back()}) {
    const io::Image img = io::read_png(png);
    EXPECT_EQ(img.width, 32);
    EXPECT_EQ(img.height, 32);
    EXPECT_EQ(img.channels, 3);
  }
  EXPECT_GT(fs::file_size(r.video), 0u);
  EXPECT_EQ(r.video, tmp_.file("maps/saliency.mp4"));

  // Only dy/dA was computed: no parameter has a gradient or moved.
  size_t i = 0;
  for (const auto& p : agent->world_model().parameters()) {
    EXPECT_FALSE(p.grad().defined());
    EXPECT_TRUE(torch::equal(p, before[i++]));
  }
  for (const auto& p : agent->behavior()->parameters()) EXPECT_FALSE(p.grad().defined());

  const auto j = r.to_json();
  EXPECT_EQ(j.at("frames_written"), steps + 1);
  EXPECT_DOUBLE_EQ(j.at("return").get<double>(), r.returns[0]);
}

// The training run's snapshot: an episode that evaluate() recorded (frames and actions),
// replayed, gives the maps that `hrssm saliency` draws while playing it (same seed, so the same
// posterior draws), every stride-th of them, and leaves torch's generator as it found it.
TEST_F(SaliencyTest, TheSnapshotOfARecordedEpisodeHasTheMapsOfPlayingIt) {
  HRSSM_SKIP_WITHOUT_MEDIA();
  const Config c = saliency_config();
  auto pool = test_support::cartpole_pool(c, 5);
  auto agent = agent::make_agent(c, pool->action_dim(), torch::kCPU);
  randomise(*agent->world_model().reward);
  torch::manual_seed(21);
  const SaliencyResult played = render_saliency(*agent, *pool, options(SaliencyTarget::kReward));

  auto eval_pool = test_support::cartpole_pool(c, 5);
  EpisodeFrames episode(16, 16);
  EvalOptions eo;
  eo.episodes = 1;
  eo.first_episode_frame = [&episode](const uint8_t* rgb) { episode.add(rgb); };
  eo.first_episode_action = [&](const float* a) { episode.add_action(a, agent->action_dim()); };
  torch::manual_seed(21);
  evaluate(*agent, *eval_pool, eo);
  const int64_t steps = played.lengths.at(0);
  ASSERT_EQ(static_cast<int64_t>(episode.frames().size()), steps + 1);
  ASSERT_EQ(static_cast<int64_t>(episode.actions().size()), steps);

  torch::manual_seed(21);
  const torch::Tensor next_draw = torch::rand({4});
  torch::manual_seed(21);
  const torch::Tensor maps = saliency_snapshot(*agent, episode, SaliencyTarget::kReward, /*max_maps=*/steps, 2, 0.5);
  EXPECT_TRUE(torch::equal(torch::rand({4}), next_draw));  // the generator was put back
  ASSERT_EQ(maps.sizes(), (std::vector<int64_t>{steps, 32, 32, 3}));
  for (int64_t t = 0; t < steps; ++t) {
    const io::Image png = io::read_png(played.pngs.at(t));
    const torch::Tensor want = torch::from_blob(const_cast<uint8_t*>(png.data.data()), {32, 32, 3}, torch::kUInt8);
    EXPECT_TRUE(torch::equal(maps[t], want)) << "frame " << t;
  }
  // At most 5 maps of 20 steps: every 4th frame.
  ASSERT_EQ(steps, 20);
  torch::manual_seed(21);
  const torch::Tensor few = saliency_snapshot(*agent, episode, SaliencyTarget::kReward, /*max_maps=*/5, 2, 0.5);
  ASSERT_EQ(few.size(0), 5);
  for (int64_t k = 0; k < 5; ++k) EXPECT_TRUE(torch::equal(few[k], maps[4 * k])) << k;
  EXPECT_EQ(saliency_snapshot(*agent, EpisodeFrames(16, 16), SaliencyTarget::kReward).size(0), 0);
}

TEST_F(SaliencyTest, FrameMapsAreNormalisedAndZeroWhereTheTargetIgnoresTheImage) {
  const Config c = saliency_config();
  auto pool = test_support::cartpole_pool(c, 2);
  auto agent = agent::make_agent(c, pool->action_dim(), torch::kCPU);
  pool->reset(0);
  const torch::Tensor image = torch::from_blob(const_cast<uint8_t*>(pool->images().data()), {1, 16, 16, 3}, torch::kUInt8);
  const torch::Tensor first = torch::ones({1}, torch::kBool);

  // Fresh heads have all-zero output layers: the prediction is constant, dy/dA = 0.
  agent::PolicyState s0;
  const SaliencyFrame flat = saliency_frame(*agent, image, first, s0, SaliencyTarget::kValue);
  ASSERT_EQ(flat.map.sizes(), (std::vector<int64_t>{1, 16, 16}));
  EXPECT_TRUE(torch::equal(flat.map, torch::zeros({1, 16, 16})));
  EXPECT_FALSE(flat.post.deter.requires_grad());

  randomise(*agent->behavior()->critic);
  torch::manual_seed(4);  // the posterior is sampled: the same draw for each map compared
  agent::PolicyState s1;
  const SaliencyFrame value = saliency_frame(*agent, image, first, s1, SaliencyTarget::kValue);
  EXPECT_FLOAT_EQ(value.map.max().item<float>(), 1.f);
  EXPECT_GE(value.map.min().item<float>(), 0.f);
  // The target is the critic's mean value at the frame's posterior.
  torch::NoGradGuard no_grad;
  const torch::Tensor v = agent->behavior()->critic->dist(world::feat(value.post)).mean();
  EXPECT_TRUE(torch::allclose(value.target, v));
  EXPECT_NE(value.target.item<float>(), flat.target.item<float>());

  // The map is of the acting (online) encoder: HRSSM's EMA copy does not change it, the online
  // encoder does.
  ASSERT_TRUE(agent->world_model().target_encoder);
  randomise(*agent->world_model().target_encoder);
  agent::PolicyState s2;
  torch::manual_seed(4);
  EXPECT_TRUE(torch::equal(saliency_frame(*agent, image, first, s2, SaliencyTarget::kValue).map, value.map));
  randomise(*agent->world_model().encoder);
  agent::PolicyState s3;
  torch::manual_seed(4);
  EXPECT_FALSE(torch::allclose(saliency_frame(*agent, image, first, s3, SaliencyTarget::kValue).map, value.map));
}

TEST_F(SaliencyTest, BadOptionsAreUsageErrors) {
  const Config c = saliency_config();
  auto pool = test_support::cartpole_pool(c, 1);
  auto agent = agent::make_agent(c, pool->action_dim(), torch::kCPU);
  SaliencyOptions o = options(SaliencyTarget::kReward);
  o.episodes = 0;
  EXPECT_THROW(render_saliency(*agent, *pool, o), UsageError);
  o = options(SaliencyTarget::kReward);
  o.alpha = 1.5;
  EXPECT_THROW(render_saliency(*agent, *pool, o), UsageError);
  o = options(SaliencyTarget::kReward);
  o.out_dir.clear();
  EXPECT_THROW(render_saliency(*agent, *pool, o), UsageError);
  EXPECT_FALSE(fs::exists(tmp_.file("maps")));
}

}  // namespace
}  // namespace hrssm::train
