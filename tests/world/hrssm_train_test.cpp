// A `debug` HRSSM training run end to end (driver, replay, env, eval, checkpoint), and the
// agent-level parameter report at paper size (docs/spec.md §10).
#include <gtest/gtest.h>
#include <torch/torch.h>

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "agent/agent.h"
#include "support/cartpole_pool.h"
#include "common/config.h"
#include "train/driver.h"

namespace hrssm::world {
namespace {

namespace fs = std::filesystem;

TEST(HrssmTrain, DebugRunEndToEnd) {
  const fs::path logdir = fs::temp_directory_path() / ("hrssm_train_test_" + std::to_string(::getpid()));
  fs::remove_all(logdir);
  // 16 px frames: 4 px patches (a 4x4 grid), blocks of 4 frames in the 8-step sequences.
  const Config config = Config::load(
      {"debug"}, {"agent=hrssm", "size=[16, 16]", "patch_size=4", "task=cartpole_balance", "tensorboard=false",
                  "steps=300", "logdir=" + logdir.string()});
  {
    auto train_envs = test_support::cartpole_pool(config, 1);
    auto eval_envs = test_support::cartpole_pool(config, 100);
    auto agent = agent::make_agent(config, train_envs->action_dim(), torch::kCPU);
    train::DriverOptions o = train::DriverOptions::from_config(config);
    o.progress = false;
    train::Driver driver(o, config, *agent, *train_envs, *eval_envs);
    ASSERT_EQ(driver.run(), 0);
    // Training calls at policy steps 50..149: 2 pretrain steps at the first, then one each.
    EXPECT_EQ(driver.counters().gradient_steps, 2 + 99);
  }
  EXPECT_TRUE(fs::exists(logdir / "checkpoint.pt"));
  std::ifstream in(logdir / "metrics.jsonl");
  int train_rows = 0;
  for (std::string line; std::getline(in, line);) {
    if (line.empty()) continue;
    const auto row = nlohmann::json::parse(line);
    if (!row.contains("model_loss")) continue;
    ++train_rows;
    for (const char* k : {"mbr_loss", "simsr_loss", "kl", "reward_loss", "cont_loss", "actor_loss", "value_loss"}) {
      ASSERT_TRUE(row.contains(k)) << k;
      EXPECT_TRUE(std::isfinite(row[k].get<double>())) << k;
    }
    EXPECT_GE(row["mbr_loss"].get<double>(), 0.0);
    EXPECT_LE(row["mbr_loss"].get<double>(), 4.0);  // squared distance of unit vectors
    ASSERT_TRUE(row.contains("mask_fraction"));
    EXPECT_NEAR(row["mask_fraction"].get<double>(), 0.5, 1e-6);  // 8 of 16 equal 4 px patches
  }
  EXPECT_GE(train_rows, 1);
  fs::remove_all(logdir);
}

TEST(HrssmTrain, AgentReportAtPaperSizeMatchesSpec) {
  const Config config = Config::load({"paper"}, {"agent=hrssm"});
  torch::NoGradGuard no_grad;
  auto agent = agent::make_agent(config, /*action_dim=*/6, torch::kCPU);
  const nlohmann::json r = agent->report();
  EXPECT_EQ(r["trainable_total"].get<int64_t>(), 10989515);            // 10.99 M
  EXPECT_EQ(r["trainable_plus_ema_targets"].get<int64_t>(), 17508235); // 17.51 M
  EXPECT_EQ(r["ema_targets"].get<int64_t>(), 690624 + 5828096);
}

}  // namespace
}  // namespace hrssm::world
