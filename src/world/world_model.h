// Abstract world model: what the agent, the trainer and the acting loop need from either the
// DreamerV3 baseline (dreamer_world_model.h) or the HRSSM model.
#pragma once

#include <torch/torch.h>

#include <map>
#include <string>
#include <utility>
#include <vector>

#include "common/rng.h"
#include "world/heads.h"
#include "world/rssm.h"
#include "world/types.h"

namespace hrssm::world {

// 0-dim detached tensors on the model's device; call .item() only when logging.
using Metrics = std::map<std::string, torch::Tensor>;

struct TrainResult {
  State start;      // detached (B, T, ...) posterior: the imagination start states
  Metrics metrics;  // e.g. model_loss, model_grad_norm, kl, dyn_loss, rep_loss, reward_loss, ...
};

class WorldModel : public torch::nn::Module {
 public:
  ~WorldModel() override = default;

  // One optimiser step on a replay batch (moved to device() inside).
  virtual TrainResult train_step(const Batch& batch) = 0;

  // Acting path: the online encoder on unmasked uint8 images (..., H, W, 3) -> (..., E).
  virtual torch::Tensor embed(const torch::Tensor& image_uint8) = 0;

  // The online RSSM (imagination and acting), the reward and continue heads.
  virtual RSSM dynamics() = 0;
  virtual DiscHead reward_head() = 0;
  virtual BernoulliHead cont_head() = 0;

  // Parameters updated by the world-model optimiser (no EMA targets).
  virtual std::vector<torch::Tensor> trainable_parameters() = 0;
  // Trainable parameter count per component (encoder, rssm, reward, cont, ...).
  virtual std::map<std::string, int64_t> named_parameter_counts() const = 0;

  virtual torch::Device device() const = 0;

  // What the reward and continue heads read for a feature: the feature itself, except in the
  // HRSSM normalised-predictor ablation (l2-normalised). Imagination feeds the heads through it
  // (added by helper "hrssm").
  virtual torch::Tensor head_input(const torch::Tensor& feat) { return feat; }

  // The world model's optimisers, for checkpoints (added by helper "agent"; default none).
  virtual std::vector<torch::optim::Optimizer*> optimizers() { return {}; }

  // A host-side random stream the training step draws from besides torch's generator (HRSSM's
  // cube masks), so checkpoints can save and restore it; nullptr when there is none.
  virtual Rng* host_rng() { return nullptr; }

  // One acting step: online obs_step on an embedding (all tensors on device()).
  std::pair<State, State> obs_step(const State& prev, const torch::Tensor& action,
                                   const torch::Tensor& embed, const torch::Tensor& is_first,
                                   bool sample = true) {
    return dynamics()->obs_step(prev, action, embed, is_first, sample);
  }
  State initial(int64_t batch) { return dynamics()->initial(batch); }
  int64_t feat_dim() { return dynamics()->options().feat_dim(); }
  int64_t action_dim() { return dynamics()->options().action_dim; }
};

}  // namespace hrssm::world
