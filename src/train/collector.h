// The train envs' side of a run: episodes started from seeded resets, and steps of given actions
// written to the replay in the reference's layout (index t holds o_t, the action that led to it
// and the reward received on arriving; an episode's first entry is its reset observation), with
// each env reset as soon as its episode ends. A callback hears of every episode that ends.
#pragma once

#include <cstdint>
#include <functional>
#include <vector>

#include "env/env_pool.h"
#include "replay/replay.h"

namespace hrssm::train {

struct EpisodeEnd {
  int env = 0;
  double episode_return = 0.0;
  int64_t length = 0;  // policy steps
};

class Collector {
 public:
  using EpisodeCallback = std::function<void(const EpisodeEnd&)>;
  // `envs` and `replay` outlive the collector; the replay has one stream per env.
  Collector(env::EnvPool& envs, replay::Replay& replay, EpisodeCallback on_episode_end);

  // Fresh episodes on every env, env i reset with `seeds[i]`, each reset observation the first
  // entry of its replay stream.
  void start_episodes(const std::vector<uint64_t>& seeds);
  // One step of every env with actions() (the raw actions, stored unclipped as the reference
  // does); envs whose episode ended are reset right away, so the policy always acts on a live
  // observation (the reference resets done envs before its next agent call).
  void step();

  // The actions of the next step(): envs x action_dim, row i for env i (reused between steps).
  std::vector<float>& actions() { return actions_; }
  env::EnvPool& envs() { return envs_; }

 private:
  // Env i's current observation as the first entry of a new episode.
  void begin_episode(int i);

  env::EnvPool& envs_;
  replay::Replay& replay_;
  EpisodeCallback on_episode_end_;
  std::vector<float> actions_;
  std::vector<double> episode_return_;  // per env, of the episode in progress
  std::vector<int64_t> episode_length_;
};

}  // namespace hrssm::train
