// A world-model probe for trained runs (`hrssm probe`): does the model predict the rewards of a
// real episode, and which actions does it think are good?
//
// One episode is played on `envs` (a pool of exactly one env) with the chosen behaviour,
// keeping the agent's posterior at every step. From each posterior the world model then imagines `horizon` steps
// (latents at their mode, so the probe is deterministic) under several action rules:
//   open_loop  the actions the episode really took next (compared with the rewards it really got)
//   actor      the actor's mode at each imagined state
//   zero, plus, minus  constant 0, +1, -1 actions
// and reports the mean predicted reward per step. A model that has learned the task ranks the
// rules the way the environment would; a gap between `open_loop` and the real rewards is model
// error. Diagnoses such as "the actor is optimal for a model that ignores the action" read
// straight off it.
#pragma once

#include <map>
#include <string>

#include <nlohmann/json.hpp>

#include "agent/agent.h"
#include "env/env_pool.h"

namespace hrssm::train {

struct ProbeOptions {
  std::string behaviour = "mode";  // mode (actor mode), sample (actor sample) or zero
  int horizon = 15;                // imagined steps per start state (>= 1)
};

struct ProbeResult {
  int steps = 0;                 // agent steps of the episode
  double real_return = 0.0;      // sum of the episode's rewards
  double mean_abs_action = 0.0;  // mean |a| over steps and action dims
  int windows = 0;               // start states with `horizon` real steps after them
  double real_reward = 0.0;      // mean real reward per step over those windows
  double open_loop_error = 0.0;  // mean |imagined - real| of the per-window mean reward
  double open_loop_corr = 0.0;   // Pearson correlation of per-window means (0 if undefined)
  std::map<std::string, double> imagined;  // rule -> mean imagined reward per step (same windows)
  double value_mean = 0.0;       // critic mean value at the episode's posteriors
  nlohmann::json to_json() const;
};

// Throws UsageError for an unknown behaviour, horizon < 1 or a pool of more than one env, and
// when the episode is shorter than the horizon.
ProbeResult probe_world_model(agent::Agent& agent, env::EnvPool& envs, const ProbeOptions& options);

}  // namespace hrssm::train
