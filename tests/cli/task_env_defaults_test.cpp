// envapi::apply_task_env_defaults: a new run's episode settings come from its task where no
// preset or override gave them (hrssm train calls it before writing config.yaml).
#include <gtest/gtest.h>

#include "common/config.h"
#include "envapi/pools.h"

namespace hrssm {
namespace {

Config derived(const std::vector<std::string>& presets, const std::vector<std::string>& sets) {
  Config c = Config::load(presets, sets);
  envapi::apply_task_env_defaults(c);
  return c;
}

TEST(TaskEnvDefaults, ManipulationTasksGetTheReferenceEpisodeWithoutAPreset) {
  for (const char* task : {"lift_cube", "rms_turn_faucet"}) {
    const Config c = derived({}, {std::string("task=") + task});
    EXPECT_EQ(c.get<int>("env.time_limit"), 100) << task;  // maniskill-tasks.md §1: 100 control steps
    EXPECT_EQ(c.get<int>("env.action_repeat"), 1) << task;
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
  const Config c = derived({}, {"task=walker_walk"});
  EXPECT_EQ(c.get<int>("env.time_limit"), 1000);
  EXPECT_EQ(c.get<int>("env.action_repeat"), 2);
  EXPECT_EQ(c.explicit_keys().count("env.time_limit"), 0u);
  EXPECT_EQ(c.explicit_keys().count("env.action_repeat"), 0u);
}

}  // namespace
}  // namespace hrssm
