// Evaluation episodes with the deterministic policy (docs/spec.md §8): used by the training
// driver every eval_every frames and by `hrssm eval`.
#pragma once

#include <cstdint>
#include <functional>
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
  // Called with every frame (RGB, HWC) of env 0's first episode, its reset frame first (the
  // training run's TensorBoard GIF); empty = none.
  std::function<void(const uint8_t* rgb)> first_episode_frame;
  // Called with env 0's raw action (action_dim floats) after each of those frames but the last
  // (the training run's Grad-CAM snapshot replays them); empty = none.
  std::function<void(const float* action)> first_episode_action;
};

struct EvalResult {
  std::vector<double> returns;  // in completion order: round by round, env index within a round
  std::vector<int64_t> lengths; // agent steps per episode
  std::vector<std::string> videos;
  // Per episode, for tasks with a success metric (Task::has_success; empty otherwise): 1 when the
  // last step was a success (ManiSkill's `success` at the episode end), and 1 when any step was.
  std::vector<int> success, success_once;
  double mean() const;
  double success_rate() const;       // mean of `success`; NaN without a metric
  double success_once_rate() const;  // mean of `success_once`; NaN without a metric
  double stddev() const;  // population std (0 for one episode)
  // {"episodes", "mean", "std", "returns", "lengths"[, "success_rate", "success_once_rate",
  // "success"][, "videos"]}
  nlohmann::json to_json() const;
};

// Runs rounds of one episode per env (every env reset at the round start, fresh agent state)
// until `episodes` episodes are complete; surplus episodes of the last round are dropped, as the
// reference keeps the first eval_episode_num. Acting is in inference mode.
EvalResult evaluate(agent::Agent& agent, env::EnvPool& envs, const EvalOptions& options);

}  // namespace hrssm::train
