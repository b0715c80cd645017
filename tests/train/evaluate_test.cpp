// Evaluation summaries: the success rate of tasks with a success metric (the manipulation tasks,
// maniskill-tasks.md §4.5 / §5.4), absent for the DMC tasks.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>

#include <torch/torch.h>

#include "agent/agent.h"
#include "common/config.h"
#include "env/env_pool.h"
#include "train/evaluate.h"

namespace hrssm::train {
namespace {

std::unique_ptr<env::EnvPool> pool_of(const std::string& task, int envs) {
  env::EnvConfig cfg;
  cfg.width = cfg.height = 16;
  cfg.action_repeat = 1;
  cfg.time_limit_steps = 20;
  return std::make_unique<env::EnvPool>(envs, 1, [=](int i) {
    return std::make_unique<env::Env>(env::make_task(task), cfg, 7 + i);
  });
}

}  // namespace

TEST(EvalResult, SuccessRatesAreMeansOfTheEpisodeFlags) {
  EvalResult r;
  r.returns = {1, 2, 3, 4};
  r.lengths = {100, 100, 100, 100};
  r.success = {1, 0, 0, 1};
  r.success_once = {1, 1, 0, 1};
  EXPECT_DOUBLE_EQ(r.success_rate(), 0.5);
  EXPECT_DOUBLE_EQ(r.success_once_rate(), 0.75);
  const nlohmann::json j = r.to_json();
  EXPECT_DOUBLE_EQ(j["success_rate"].get<double>(), 0.5);
  EXPECT_EQ(j["success"].size(), 4u);
  EvalResult dmc;
  dmc.returns = {1};
  dmc.lengths = {10};
  EXPECT_TRUE(std::isnan(dmc.success_rate()));
  EXPECT_FALSE(dmc.to_json().contains("success_rate"));
}

TEST(Evaluate, ManipulationTasksReportSuccessDmcDoesNot) {
  const Config c = Config::load({"debug"}, {"size=[16, 16]", "patch_size=4", "agent=dreamerv3"});
  for (const char* task : {"lift_cube", "cartpole_balance"}) {
    SCOPED_TRACE(task);
    auto envs = pool_of(task, 2);
    auto agent = agent::make_agent(c, envs->action_dim(), torch::kCPU);
    EvalOptions o;
    o.episodes = 3;
    const EvalResult r = evaluate(*agent, *envs, o);
    ASSERT_EQ(r.returns.size(), 3u);
    if (std::string(task) == "lift_cube") {
      ASSERT_EQ(r.success.size(), 3u);
      for (size_t i = 0; i < 3; ++i) EXPECT_LE(r.success[i], r.success_once[i]);
      EXPECT_EQ(r.success_rate(), 0.0);  // an untrained agent does not lift the cube in 20 steps
    } else {
      EXPECT_TRUE(r.success.empty());
    }
  }
}

}  // namespace hrssm::train
