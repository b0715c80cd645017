// The small cartpole_balance env pools that the end-to-end training tests drive: 16x16 frames,
// the config's action repeat, time limit and env count, env i seeded with seed + i.
#pragma once

#include <memory>

#include "env/env_pool.h"
#include "env/task.h"
#include "common/config.h"

namespace hrssm::test_support {

inline std::unique_ptr<env::EnvPool> cartpole_pool(const Config& c, uint64_t seed) {
  env::EnvConfig cfg;
  cfg.width = cfg.height = 16;
  cfg.action_repeat = c.get<int>("action_repeat");
  cfg.time_limit_steps = c.get<int>("time_limit");
  return std::make_unique<env::EnvPool>(c.get<int>("envs"), 1, [=](int i) {
    return std::make_unique<env::Env>(env::make_task("cartpole_balance"), cfg, seed + i);
  });
}

}  // namespace hrssm::test_support
