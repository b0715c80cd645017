// The env pools of the public API (include/hrssm/env.h) and of the program (`hrssm train`,
// `eval`, ...) come from here, so both seed their envs the same way.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "common/config.h"
#include "distract/spec.h"
#include "env/env.h"
#include "env/env_pool.h"
#include "hrssm/env.h"

namespace hrssm::envapi {

// A pool of `count` envs of `task` with the distraction `spec`: env i is seeded from the stream
// "<role>_env" i of `seed` and its distraction from "<role>_distraction" i (role: "train" or
// "eval"). threads 0 = min(count, hardware cores).
std::unique_ptr<env::EnvPool> make_pool(const std::string& task, const env::EnvConfig& cfg,
                                        const distract::DistractionSpec& spec, uint64_t seed,
                                        const std::string& role, int count, int threads = 0);

// The config's `env` block for its task (camera -1 = the task's own camera); UsageError for
// values out of range.
env::EnvConfig run_env_config(const Config& config);

// The task's own episode settings for the keys that no preset or override set: env.time_limit
// from TaskTraits::time_limit_steps and env.action_repeat from its default_action_repeat. The DMC
// tasks keep the defaults (1000 frames, repeat 2); lift_cube and turn_faucet get 100 and 1, the
// reference's realistic_maniskill settings, so `hrssm train --task lift_cube` needs no preset for
// them. `hrssm train` applies it before writing the run's config.yaml, which so holds what the
// run used (a resumed run reads that file and does not derive them again); `hrssm rollout`,
// `render` and `debug dump-step` apply it too. Returns the keys it set from the task.
std::vector<std::string> apply_task_env_defaults(Config& config);

// hrssm.simsr_reward_scale as a number: for -1 (the default) the task's own factor, 1 for the DMC
// tasks and 2/6.5 and 0.2 for lift_cube and turn_faucet (maniskill-tasks.md §1); the run setup
// writes it into the config its agent is built from, so the world layer reads a number.
void resolve_bisim_reward_scale(Config& config);

// Public options <-> the internal env config and distraction spec. distraction_spec validates.
// An action repeat of 0 becomes `task`'s own (TaskTraits::default_action_repeat, else the config's).
env::EnvConfig env_config(const EnvOptions& options, const std::string& task);
distract::DistractionSpec distraction_spec(const EnvOptions& options);
EnvOptions public_options(const env::EnvConfig& cfg, const distract::DistractionSpec& spec);

}  // namespace hrssm::envapi
