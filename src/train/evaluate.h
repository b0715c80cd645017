// Evaluation episodes with the deterministic policy (docs/spec.md §8): used by the training
// driver every eval_every frames and by `hrssm eval`.
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "agent/agent.h"
#include "env/env_pool.h"

namespace hrssm::train {

struct EvalOptions {
  int episodes = 10;
  bool training_policy = false;  // false: actor mode (the reference's evaluation); true: sample
  std::string video_dir;         // non-empty: write <video_dir>/<prefix>episode_<k>.mp4 per episode
  std::string video_prefix;
  double video_fps = 25.0;
};

struct EvalResult {
  std::vector<double> returns;  // in completion order: round by round, env index within a round
  std::vector<int64_t> lengths; // agent steps per episode
  std::vector<std::string> videos;
  double mean() const;
  double stddev() const;  // population std (0 for one episode)
  nlohmann::json to_json() const;  // {"episodes", "mean", "std", "returns", "lengths"[, "videos"]}
};

// Runs rounds of one episode per env (every env reset at the round start, fresh agent state)
// until `episodes` episodes are complete; surplus episodes of the last round are dropped, as the
// reference keeps the first eval_episode_num. Acting is in inference mode.
EvalResult evaluate(agent::Agent& agent, env::EnvPool& envs, const EvalOptions& options);

}  // namespace hrssm::train
