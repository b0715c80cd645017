// The collector writes the train envs' steps into the replay in the reference's layout (a reset
// entry, then one entry per step) and reports each episode's return and length as it ends.
#include <gtest/gtest.h>

#include <memory>
#include <stdexcept>
#include <vector>

#include "common/rng.h"
#include "env/env_pool.h"
#include "env/task.h"
#include "train/collector.h"

namespace hrssm::train {
namespace {

constexpr int kEnvs = 2;
constexpr int kTimeLimit = 20;

std::unique_ptr<env::EnvPool> cartpole_pool() {
  env::EnvConfig cfg;
  cfg.width = cfg.height = 16;
  cfg.action_repeat = 1;
  cfg.time_limit_steps = kTimeLimit;
  return std::make_unique<env::EnvPool>(kEnvs, 1, [=](int i) {
    return std::make_unique<env::Env>(env::make_task("cartpole_balance"), cfg, 7 + i);
  });
}

replay::ReplayOptions replay_for(const env::EnvPool& pool) {
  replay::ReplayOptions o;
  o.height = o.width = 16;
  o.action_dim = pool.action_dim();
  o.num_envs = kEnvs;
  o.capacity = 1000;
  o.chunk_steps = 64;
  return o;
}

TEST(Collector, StepsGoIntoTheReplayAndEndedEpisodesAreReported) {
  auto pool = cartpole_pool();
  replay::Replay replay(replay_for(*pool), Rng(3));
  std::vector<EpisodeEnd> ended;
  Collector collector(*pool, replay, [&](const EpisodeEnd& e) { ended.push_back(e); });
  const std::vector<uint64_t> seeds{11, 12};
  collector.start_episodes(seeds);
  EXPECT_EQ(replay.size(), kEnvs);  // the reset observations
  for (auto& a : collector.actions()) a = 0.5f;

  // A twin pool with the same resets and actions gives each env's first-episode return.
  auto twin = cartpole_pool();
  for (int i = 0; i < kEnvs; ++i) twin->env(i).reset(seeds[i]);
  for (int i = 0; i < kEnvs; ++i) twin->reset(i);
  std::vector<double> first_return(kEnvs, 0.0);
  for (int t = 0; t < kTimeLimit; ++t) {
    twin->step(collector.actions().data());
    for (int i = 0; i < kEnvs; ++i) first_return[i] += twin->rewards()[i];
  }

  const int steps = 2 * kTimeLimit + 5;
  for (int t = 0; t < steps; ++t) collector.step();
  ASSERT_EQ(ended.size(), 4u);  // two episodes per env, at steps 20 and 40
  for (int k = 0; k < 4; ++k) {
    EXPECT_EQ(ended[k].env, k % kEnvs);
    EXPECT_EQ(ended[k].length, kTimeLimit);
  }
  for (int i = 0; i < kEnvs; ++i) {
    EXPECT_DOUBLE_EQ(ended[i].episode_return, first_return[i]) << "env " << i;
    EXPECT_GT(ended[i].episode_return, 0.0);
    EXPECT_LE(ended[i].episode_return, kTimeLimit);
  }
  // Each episode: its reset entry and one entry per step; the third is 5 steps in.
  EXPECT_EQ(replay.size(), kEnvs + steps * kEnvs + 2 * kEnvs);
  EXPECT_EQ(replay.episode_lengths(), (std::vector<int64_t>{21, 21, 21, 21, 6, 6}));
  // The stored actions are the raw ones given (zeros on reset entries).
  const replay::Batch batch = replay.sample(4, 8);
  const torch::Tensor a = batch.action;
  EXPECT_TRUE(torch::logical_or(a == 0.5f, a == 0.f).all().item<bool>());
  EXPECT_TRUE((a == 0.5f).any().item<bool>());
}

TEST(Collector, StartingEpisodesNeedsOneSeedPerEnv) {
  auto pool = cartpole_pool();
  replay::Replay replay(replay_for(*pool), Rng(3));
  Collector collector(*pool, replay, [](const EpisodeEnd&) {});
  EXPECT_THROW(collector.start_episodes({1}), std::logic_error);
  EXPECT_EQ(replay.size(), 0);
}

}  // namespace
}  // namespace hrssm::train
