// The world-model probe on a small untrained agent whose reward head is given random weights
// (its output layer starts at zero, which would make every prediction 0).
#include <gtest/gtest.h>
#include <torch/torch.h>

#include <vector>

#include "agent/agent.h"
#include "common/error.h"
#include "support/cartpole_pool.h"
#include "common/config.h"
#include "train/probe.h"

namespace hrssm::train {
namespace {

Config probe_config() {
  return Config::load({"debug"}, {"size=[16, 16]", "task=cartpole_balance", "tensorboard=false"});
}

std::unique_ptr<agent::Agent> agent_with_random_reward_head(const Config& c, int64_t action_dim) {
  auto agent = agent::make_agent(c, action_dim, torch::kCPU);
  torch::NoGradGuard no_grad;
  for (auto& p : agent->world_model().reward->parameters()) p.normal_(0.0, 0.5);
  return agent;
}

// Rewards of a zero-action episode of the same seeded env, stepped directly.
std::vector<float> zero_episode_rewards(const Config& c, uint64_t seed) {
  auto pool = test_support::cartpole_pool(c, seed);
  pool->reset(0);
  std::vector<float> rewards;
  const std::vector<float> zero(static_cast<size_t>(pool->action_dim()), 0.f);
  do {
    pool->step(zero.data());
    rewards.push_back(pool->rewards()[0]);
  } while (!pool->is_last()[0]);
  return rewards;
}

TEST(ProbeTest, ZeroBehaviourMatchesADirectRolloutAndTheZeroRule) {
  const Config c = probe_config();
  auto pool = test_support::cartpole_pool(c, 7);
  auto agent = agent_with_random_reward_head(c, pool->action_dim());
  ProbeOptions o;
  o.behaviour = "zero";
  o.horizon = 5;
  const ProbeResult r = probe_world_model(*agent, *pool, o);

  const std::vector<float> rewards = zero_episode_rewards(c, 7);
  const int steps = static_cast<int>(rewards.size());
  EXPECT_EQ(steps, c.get<int>("time_limit") / c.get<int>("action_repeat"));
  EXPECT_EQ(r.steps, steps);
  EXPECT_EQ(r.windows, steps - o.horizon + 1);
  double total = 0.0, windows = 0.0;
  for (int i = 0; i < steps; ++i) total += rewards[i];
  for (int i = 0; i + o.horizon <= steps; ++i)
    for (int k = 0; k < o.horizon; ++k) windows += rewards[i + k] / o.horizon;
  EXPECT_NEAR(r.real_return, total, 1e-3);
  EXPECT_NEAR(r.real_reward, windows / r.windows, 1e-4);
  EXPECT_EQ(r.mean_abs_action, 0.0);
  // The episode's actions were zeros, so the open-loop rollout is the zero rule's.
  EXPECT_NEAR(r.imagined.at("open_loop"), r.imagined.at("zero"), 1e-6);
  EXPECT_NE(r.imagined.at("zero"), 0.0);
  // The imagined rollouts see the action: +1 and -1 give different predictions.
  EXPECT_GT(std::abs(r.imagined.at("plus") - r.imagined.at("minus")), 1e-6);
  const auto j = r.to_json();
  EXPECT_EQ(j.at("imagined_reward_per_step").size(), 5u);
}

TEST(ProbeTest, ActorBehaviourActsAndBadOptionsAreUsageErrors) {
  const Config c = probe_config();
  auto pool = test_support::cartpole_pool(c, 3);
  auto agent = agent_with_random_reward_head(c, pool->action_dim());
  ProbeOptions o;
  o.horizon = 3;
  const ProbeResult r = probe_world_model(*agent, *pool, o);
  EXPECT_GT(r.mean_abs_action, 0.0);
  EXPECT_GE(r.open_loop_corr, -1.0);
  EXPECT_LE(r.open_loop_corr, 1.0);
  o.behaviour = "greedy";
  EXPECT_THROW(probe_world_model(*agent, *pool, o), UsageError);
  o.behaviour = "mode";
  o.horizon = 10000;
  EXPECT_THROW(probe_world_model(*agent, *pool, o), UsageError);
  o.horizon = 3;
  auto two_envs = test_support::cartpole_pool(Config::load({"debug"}, {"size=[16, 16]", "envs=2"}), 3);
  EXPECT_THROW(probe_world_model(*agent, *two_envs, o), UsageError);
}

}  // namespace
}  // namespace hrssm::train
