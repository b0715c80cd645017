// A `debug` training run of cartpole_balance on 16x16 frames, built as `hrssm train` builds one,
// for the tests that drive a Driver end to end (1 train env, eval envs seeded from 100).
#pragma once

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "agent/agent.h"
#include "common/config.h"
#include "support/cartpole_pool.h"
#include "train/driver.h"

namespace hrssm::train {
namespace {

// `extra`: more key=value overrides, applied last.
Config debug_config(double steps, const std::string& agent = "dreamerv3", const std::vector<std::string>& extra = {}) {
  // 16 px frames: HRSSM's cube mask needs 4 px patches for a 4x4 grid (the default 10 px would
  // leave one patch and no random choice).
  std::vector<std::string> overrides = {"agent=" + agent, "size=[16, 16]", "patch_size=4", "task=cartpole_balance",
                                        "tensorboard=false", "steps=" + std::to_string(static_cast<int>(steps))};
  overrides.insert(overrides.end(), extra.begin(), extra.end());
  return Config::load({"debug"}, overrides);
}

struct DriverRun {
  Config config;
  std::unique_ptr<env::EnvPool> train_envs, eval_envs;
  std::unique_ptr<agent::Agent> agent;
  std::unique_ptr<Driver> driver;
  DriverRun(double steps, const std::filesystem::path& logdir, const std::string& agent_name = "dreamerv3",
            const std::vector<std::string>& extra = {})
      : config(debug_config(steps, agent_name, extra)) {
    config.set("logdir", logdir.string());
    train_envs = test_support::cartpole_pool(config, 1);
    eval_envs = test_support::cartpole_pool(config, 100);
    agent = agent::make_agent(config, train_envs->action_dim(), torch::kCPU);
    DriverOptions o = DriverOptions::from_config(config);
    o.progress = false;
    driver = std::make_unique<Driver>(o, config, *agent, *train_envs, *eval_envs);
  }
};

}  // namespace
}  // namespace hrssm::train
