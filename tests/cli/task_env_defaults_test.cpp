// A task's episode settings apply wherever an env is built from its name, unless the user gave
// them: envapi::apply_task_env_defaults (what `hrssm train` writes into config.yaml, and what
// `--print-config` shows) and `hrssm rollout`, whose first row says which applied.
#include <gtest/gtest.h>

#include <filesystem>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "cli/run_setup.h"
#include "common/config.h"
#include "envapi/pools.h"
#include "world/world_config.h"
#include "support/program.h"

namespace hrssm {
namespace {

Config derived(const std::vector<std::string>& presets, const std::vector<std::string>& sets) {
  Config c = Config::load(presets, sets);
  envapi::apply_task_env_defaults(c);
  return c;
}

TEST(TaskEnvDefaults, ManipulationTasksGetTheReferenceEpisodeWithoutAPreset) {
  for (const char* task : {"lift_cube", "rms_turn_faucet"}) {
    Config c = Config::load({}, {std::string("task=") + task});
    const std::vector<std::string> set = envapi::apply_task_env_defaults(c);
    EXPECT_EQ(c.get<int>("env.time_limit"), 100) << task;  // maniskill-tasks.md §1: 100 control steps
    EXPECT_EQ(c.get<int>("env.action_repeat"), 1) << task;
    EXPECT_EQ(set, (std::vector<std::string>{"env.time_limit", "env.action_repeat"})) << task;
  }
}

TEST(TaskEnvDefaults, WhatAPresetOrOverrideGaveIsKept) {
  const Config c = derived({}, {"task=lift_cube", "env.action_repeat=2", "env.time_limit=250"});
  EXPECT_EQ(c.get<int>("env.action_repeat"), 2);
  EXPECT_EQ(c.get<int>("env.time_limit"), 250);
  // The debug preset sets time_limit (100) but not the action repeat.
  const Config d = derived({"debug"}, {"task=turn_faucet"});
  EXPECT_EQ(d.get<int>("env.time_limit"), 100);
  EXPECT_EQ(d.get<int>("env.action_repeat"), 1);
}

TEST(TaskEnvDefaults, DmcTasksKeepTheConfigDefaultsUntouched) {
  Config c = Config::load({}, {"task=walker_walk"});
  EXPECT_TRUE(envapi::apply_task_env_defaults(c).empty());
  EXPECT_EQ(c.get<int>("env.time_limit"), 1000);
  EXPECT_EQ(c.get<int>("env.action_repeat"), 2);
  EXPECT_EQ(c.explicit_keys().count("env.time_limit"), 0u);
  EXPECT_EQ(c.explicit_keys().count("env.action_repeat"), 0u);
}

// hrssm.simsr_reward_scale -1 is the task's factor (maniskill-tasks.md §1), resolved by the run setup.
// The public EnvPool's options (hrssm/env.h): action_repeat 0, the default, is the task's own.
TEST(TaskEnvDefaults, ThePublicEnvOptionsTakeTheTasksActionRepeat) {
  const EnvOptions defaults;
  EXPECT_EQ(defaults.action_repeat, 0);
  EXPECT_EQ(envapi::env_config(defaults, "lift_cube").action_repeat, 1);
  EXPECT_EQ(envapi::env_config(defaults, "rms_turn_faucet").action_repeat, 1);
  EXPECT_EQ(envapi::env_config(defaults, "cartpole_swingup").action_repeat, 2);
  EnvOptions given;
  given.action_repeat = 3;
  EXPECT_EQ(envapi::env_config(given, "lift_cube").action_repeat, 3);
  given.action_repeat = -1;
  EXPECT_THROW(envapi::env_config(given, "lift_cube"), UsageError);
}

TEST(BisimRewardScale, TheRunSetupGivesTheWorldModelTheTasksFactor) {
  const std::vector<std::pair<std::string, double>> tasks = {
      {"walker_walk", 1.0}, {"rms_lift_cube", 2.0 / 6.5}, {"turn_faucet", 0.2}};
  for (const auto& [task, factor] : tasks) {
    Config c = Config::load({"debug"}, {"task=" + task});
    envapi::resolve_bisim_reward_scale(c);
    EXPECT_DOUBLE_EQ(c.get<double>("hrssm.simsr_reward_scale"), factor) << task;
    EXPECT_DOUBLE_EQ(world::world_model_options(c, "hrssm", 7, torch::kCPU).bisim.simsr_reward_scale, factor) << task;
  }
  const Config lift = Config::load({"debug"}, {"task=lift_cube", "size=[16, 16]"});
  const auto agent = cli::make_run_agent(lift, 7, torch::kCPU);
  EXPECT_DOUBLE_EQ(agent->world_model().options().bisim.simsr_reward_scale, 2.0 / 6.5);
  EXPECT_DOUBLE_EQ(lift.get<double>("hrssm.simsr_reward_scale"), -1.0);  // the run's own config is kept
}

TEST(BisimRewardScale, AGivenNumberIsKept) {
  Config c = Config::load({}, {"task=turn_faucet", "hrssm.simsr_reward_scale=1"});
  envapi::resolve_bisim_reward_scale(c);
  EXPECT_DOUBLE_EQ(c.get<double>("hrssm.simsr_reward_scale"), 1.0);
}

// `hrssm rollout` end to end: its rows, parsed.
class RolloutEpisodes : public test_support::ProgramTest {
 protected:
  std::vector<nlohmann::json> rollout(const std::string& args) const {
    const test_support::ProgramResult r = hrssm("rollout --policy zero --out R.jsonl " + args);
    EXPECT_EQ(r.code, 0) << r.err;
    std::vector<nlohmann::json> rows;
    std::istringstream lines(test_support::read_all(path("R.jsonl")));
    for (std::string line; std::getline(lines, line);) rows.push_back(nlohmann::json::parse(line));
    return rows;
  }
  // The rows t that end an episode.
  static std::vector<int> episode_ends(const std::vector<nlohmann::json>& rows) {
    std::vector<int> ends;
    for (const auto& row : rows)
      if (row.at("is_last").get<bool>()) ends.push_back(row.at("t").get<int>());
    return ends;
  }
};

TEST_F(RolloutEpisodes, LiftCubePlaysItsOwnHundredStepEpisodesAtRepeatOne) {
  const auto rows = rollout("--task lift_cube --steps 101");
  ASSERT_EQ(rows.size(), 102u);
  EXPECT_EQ(episode_ends(rows), std::vector<int>{100});  // 100 agent steps = 100 control steps
  EXPECT_TRUE(rows[101].at("is_first").get<bool>());
  const nlohmann::json& env = rows[0].at("env");
  EXPECT_EQ(env.at("action_repeat"), 1);
  EXPECT_EQ(env.at("time_limit"), 100);
  EXPECT_EQ(env.at("set_by").at("action_repeat"), "task");
  EXPECT_EQ(env.at("set_by").at("time_limit"), "task");
  EXPECT_FALSE(rows[1].contains("env"));  // only the first row
}

TEST_F(RolloutEpisodes, TheFlagOverridesTheTasksActionRepeat) {
  const auto rows = rollout("--task lift_cube --steps 60 --action-repeat 2");
  EXPECT_EQ(episode_ends(rows), std::vector<int>{50});  // the task's 100 control steps, 2 per agent step
  EXPECT_EQ(rows.at(0).at("env").at("action_repeat"), 2);
  EXPECT_EQ(rows.at(0).at("env").at("set_by").at("action_repeat"), "--action-repeat");
}

TEST_F(RolloutEpisodes, DmcTasksPlayTheConfigDefaults) {
  const auto rows = rollout("--task cartpole_balance --steps 3");
  const nlohmann::json& env = rows.at(0).at("env");
  EXPECT_EQ(env.at("action_repeat"), 2);
  EXPECT_EQ(env.at("time_limit"), 1000);
  EXPECT_EQ(env.at("set_by").at("action_repeat"), "default");
  EXPECT_EQ(env.at("set_by").at("time_limit"), "default");
}

using TaskEnvDefaultsPrintConfig = test_support::ProgramTest;

TEST_F(TaskEnvDefaultsPrintConfig, ANewLiftCubeRunPrintsTheTasksEpisode) {
  const test_support::ProgramResult r = hrssm("train --task lift_cube --logdir run --print-config");
  ASSERT_EQ(r.code, 0) << r.err;
  const Config c = Config::from_yaml_text(r.out);
  EXPECT_EQ(c.get<int>("env.action_repeat"), 1);
  EXPECT_EQ(c.get<int>("env.time_limit"), 100);
  EXPECT_FALSE(std::filesystem::exists(path("run")));  // --print-config writes nothing
}

}  // namespace
}  // namespace hrssm
