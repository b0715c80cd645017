// Grad-CAM saliency over evaluation episodes (`hrssm saliency`): where the encoder looks when
// the world model predicts reward or value. The paper's appendix figure: HRSSM attends to the
// agent, DreamerV3 to the background.
//
// The agent plays each episode as `hrssm eval` does (actor mode, its eval noise, the recurrent
// state kept from step to step; the posterior is the one the action is taken from). At every
// frame o_t, with A the last conv stage of the ACTING encoder (WorldModel::encoder, the online
// one: for HRSSM it sees unmasked frames when acting, its EMA raw-branch copy only trains) and
// s_t the posterior after observing o_t, the map is Grad-CAM (nn/grad_cam.h) of
//   reward: the reward head's mean prediction at s_t (what WorldModel::predict_reward gives)
//   value:  the critic's mean value at s_t
// with respect to A, upsampled to the image and normalised to [0, 1]. Gradients reach only A
// (torch::autograd::grad): no parameter gets a .grad and nothing is updated.
#pragma once

#include <torch/torch.h>

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "agent/agent.h"
#include "env/env_pool.h"
#include "train/run_media.h"

namespace hrssm::train {

enum class SaliencyTarget { kReward, kValue };
// "reward" or "value"; anything else is a UsageError naming it.
SaliencyTarget parse_saliency_target(const std::string& name);
std::string saliency_target_name(SaliencyTarget target);

// The scalar Grad-CAM explains, at posterior features (N, F) -> (N), differentiable.
torch::Tensor saliency_target_value(agent::Agent& agent, const torch::Tensor& feat, SaliencyTarget target);

// One acting step with its map.
struct SaliencyFrame {
  torch::Tensor map;     // (N, H, W) in [0, 1] at the image size, on the agent's device
  torch::Tensor target;  // (N) the target's value, detached
  world::State post;     // the posterior of this frame, detached (act() takes it)
};

// Observes `image` (uint8 (N, H, W, 3), any device) with is_first (N) from `state`'s history,
// as Agent::policy does, and computes the map. Runs with gradient enabled: not under
// InferenceMode. `state` is started when empty but not moved on: call agent.act(frame.post, ...).
SaliencyFrame saliency_frame(agent::Agent& agent, const torch::Tensor& image, const torch::Tensor& is_first,
                             agent::PolicyState& state, SaliencyTarget target);

// A jet-like colour map: v (...) in [0, 1] -> RGB (..., 3) in [0, 1]; dark blue at 0, cyan,
// yellow, dark red at 1 (piecewise linear, as matplotlib's "jet").
torch::Tensor jet_colormap(const torch::Tensor& v);

// The map blended over the frame: (1 - alpha) * image + alpha * jet(map), then each pixel
// repeated `scale` times in both directions (nearest, so the 64x64 observation stays crisp).
// image uint8 (H, W, 3), map (H, W) in [0, 1], same device -> uint8 (H*scale, W*scale, 3).
torch::Tensor heat_overlay(const torch::Tensor& image, const torch::Tensor& map, int64_t scale, double alpha);

struct SaliencyOptions {
  SaliencyTarget target = SaliencyTarget::kReward;
  int episodes = 1;
  std::string out_dir;   // gets frame_NNNN.png (numbered across episodes) and saliency.mp4
  int64_t scale = 4;     // upscaling of the written frames
  double alpha = 0.5;    // weight of the heat map in the blend
  double fps = 25.0;
  bool progress = true;  // a line on stderr per episode
};

struct SaliencyResult {
  int frames = 0;                // PNGs written (= video frames): every observation, both ends included
  std::vector<double> returns;   // per episode
  std::vector<int64_t> lengths;  // agent steps per episode (frames = steps + 1 per episode)
  std::vector<std::string> pngs; // in frame order
  std::string video;
  int width = 0, height = 0;     // of the written frames
  double target_mean = 0.0;      // mean target value over the frames
  int zero_maps = 0;             // frames whose map is all zero (the target ignores the image there)
  // {frames_written, episodes, returns, return (their mean), lengths, width, height, video,
  //  first_frame, last_frame, target_mean, zero_maps}
  nlohmann::json to_json() const;
};

// Plays options.episodes episodes on env 0 of `envs` and writes the frames and the video.
// UsageError for episodes < 1, scale < 1, alpha outside [0, 1] or an empty out_dir.
SaliencyResult render_saliency(agent::Agent& agent, env::EnvPool& envs, const SaliencyOptions& options);

// The training run's Grad-CAM snapshot (TensorBoard media): a recorded episode (frames o_0..o_T,
// the action a_t taken after o_t) replayed through the agent from a fresh state, each o_t
// observed after a_{t-1} as when it was played, and every stride-th frame's
// heat_overlay(frame, map, scale, alpha) kept, stride = ceil(T / max_maps).
// The posterior's draws are the replay's own; torch's generator of the agent's device is put
// back after, so that the run draws the same numbers with or without the snapshot.
// Returns uint8 (K, H*scale, W*scale, 3) on the CPU, K <= max_maps; K = 0 for an empty episode.
torch::Tensor saliency_snapshot(agent::Agent& agent, const EpisodeFrames& episode, SaliencyTarget target,
                                int64_t max_maps = 50, int64_t scale = 2, double alpha = 0.5);

}  // namespace hrssm::train
