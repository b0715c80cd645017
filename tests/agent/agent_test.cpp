#include <gtest/gtest.h>

#include <cmath>
#include <torch/torch.h>

#include "agent/agent.h"
#include "common/error.h"
#include "common/config.h"

namespace hrssm::agent {
namespace {

Config debug_config() { return Config::load({"debug"}, {"agent=dreamerv3", "size=[16, 16]"}); }

world::Batch random_batch(int64_t b, int64_t t, int64_t a, int64_t size) {
  world::Batch batch;
  batch.image = torch::randint(0, 256, {b, t, size, size, 3}, torch::kUInt8);
  batch.action = torch::rand({b, t, a}) * 2 - 1;
  batch.reward = torch::rand({b, t});
  batch.is_first = torch::zeros({b, t}, torch::kBool);
  batch.is_first.index_put_({torch::indexing::Slice(), 0}, true);
  batch.is_terminal = torch::zeros({b, t}, torch::kBool);
  return batch;
}

TEST(Agent, PaperPresetHasTheSpecParameterCounts) {
  // Spec 10, DreamerV3 (49d12ba), A = 6: 17.93 M trainable (WM 15.69 M), 19.11 M with the slow critic.
  const Config c = Config::load({"paper"}, {"agent=dreamerv3"});
  torch::NoGradGuard g;
  auto agent = make_agent(c, 6, torch::kCPU);
  const nlohmann::json r = agent->report();
  EXPECT_EQ(r["world_model"]["encoder"].get<int64_t>(), 690624);
  EXPECT_EQ(r["world_model"]["rssm"].get<int64_t>(), 5778944);
  EXPECT_EQ(r["world_model"]["decoder"].get<int64_t>(), 6985667);
  EXPECT_EQ(r["world_model"]["reward"].get<int64_t>(), 1181439);
  EXPECT_EQ(r["world_model"]["cont"].get<int64_t>(), 1051137);
  EXPECT_EQ(r["actor"].get<int64_t>(), 1056780);
  EXPECT_EQ(r["critic"].get<int64_t>(), 1181439);
  EXPECT_EQ(r["slow_critic"].get<int64_t>(), 1181439);
  EXPECT_EQ(r["trainable_total"].get<int64_t>(), 17926030);
  EXPECT_EQ(r["all_parameters"].get<int64_t>(), 17926030 + 1181439);
}

TEST(Agent, PolicyShapesBoundsAndState) {
  auto agent = make_agent(debug_config(), 2, torch::kCPU);
  const torch::Tensor image = torch::randint(0, 256, {3, 16, 16, 3}, torch::kUInt8);
  const torch::Tensor first = torch::ones({3}, torch::kUInt8);
  PolicyState state;
  const torch::Tensor mode = agent->policy(image, first, state, /*training=*/false);
  ASSERT_EQ(mode.sizes(), (std::vector<int64_t>{3, 2}));
  EXPECT_LT(mode.abs().max().item<float>(), 1.0f);  // tanh mean
  ASSERT_FALSE(state.empty());
  EXPECT_EQ(state.latent.deter.sizes(), (std::vector<int64_t>{3, 32}));
  EXPECT_EQ(state.latent.stoch.sizes(), (std::vector<int64_t>{3, 4, 4}));
  EXPECT_TRUE(torch::equal(state.action, mode));
  // Training actions are Normal samples around the mode with std in [0.1, 1].
  torch::Tensor diffs = torch::zeros({0});
  for (int i = 0; i < 20; ++i) {
    PolicyState s;
    const torch::Tensor m = agent->policy(image, first, s, false);
    PolicyState s2;
    const torch::Tensor a = agent->policy(image, first, s2, true);
    diffs = torch::cat({diffs, (a - m).flatten()});
  }
  const double std = diffs.std().item<double>();
  EXPECT_GT(std, 0.05);
  EXPECT_LT(std, 1.5);
}

TEST(Agent, TrainRunsBothStepsAndReportsTheirMetrics) {
  auto agent = make_agent(debug_config(), 2, torch::kCPU);
  const world::Metrics m = agent->train(random_batch(2, 8, 2, 16));
  for (const char* key : {"model_loss", "kl", "reward_loss", "actor_loss", "value_loss", "actor_entropy", "ema_095"}) {
    ASSERT_TRUE(m.count(key)) << key;
    EXPECT_TRUE(std::isfinite(m.at(key).item<double>())) << key;
  }
  EXPECT_EQ(agent->behavior_updates(), 1);
}

TEST(Agent, SameSeedSameInitialWeights) {
  auto a = make_agent(debug_config(), 2, torch::kCPU);
  auto b = make_agent(debug_config(), 2, torch::kCPU);
  const auto pa = a->world_model().parameters();
  const auto pb = b->world_model().parameters();
  ASSERT_EQ(pa.size(), pb.size());
  for (size_t i = 0; i < pa.size(); ++i) EXPECT_TRUE(torch::equal(pa[i], pb[i]));
  auto c = make_agent(Config::load({"debug"}, {"agent=dreamerv3", "size=[16, 16]", "seed=5"}), 2, torch::kCPU);
  bool differ = false;
  const auto pc = c->world_model().parameters();
  for (size_t i = 0; i < pa.size(); ++i) differ |= !torch::equal(pa[i], pc[i]);
  EXPECT_TRUE(differ);
}

TEST(Agent, CheckpointPartsNameEveryOptimiser) {
  auto agent = make_agent(debug_config(), 2, torch::kCPU);
  const auto opts = agent->checkpoint_optimizers();
  ASSERT_EQ(opts.size(), 3u);
  EXPECT_EQ(opts[0].first, "world_model_0");
  EXPECT_EQ(agent->checkpoint_modules().size(), 2u);
}

TEST(Agent, UnknownAgentAndUnsupportedConfigAreUsageErrors) {
  EXPECT_THROW(make_agent(Config::load({"debug"}, {"agent=dreamerv4"}), 2, torch::kCPU), UsageError);
  EXPECT_THROW(make_agent(Config::load({"debug"}, {"agent=dreamerv3", "behavior.horizon=1"}), 2, torch::kCPU),
               UsageError);
}

}  // namespace
}  // namespace hrssm::agent
