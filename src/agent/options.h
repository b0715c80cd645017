// Config -> option structs of the world model and the actor-critic (docs/spec.md §1.1).
#pragma once

#include <torch/torch.h>

#include "agent/actor_critic.h"
#include "common/config.h"
#include "world/dreamer_world_model.h"

namespace hrssm::agent {

// The DreamerV3 baseline's networks and optimiser from the config keys (dyn_*, units,
// *_layers, cnn_depth, minres, size, model_lr, opt_eps, grad_clip, kl/loss scales).
world::DreamerWorldModelOptions dreamer_world_model_options(const Config& config,
                                                            int64_t action_dim,
                                                            const torch::Device& device);

// The config's `behavior` block: imagination (horizon, discount, lambda, sampling, return
// normalisation) and acting (posterior sampling, action noise).
struct BehaviorSettings {
  double discount = 0, lambda = 0;
  int64_t horizon = 0;
  bool imag_sample = true, return_normalization = true, collect_dyn_sample = true;
  double expl_amount = 0, eval_noise = 0;  // std of Gaussian noise on training / evaluation actions
};
BehaviorSettings behavior_settings(const Config& config);

// The actor-critic from the config keys (actor_*, value_*, discount, discount_lambda,
// imag_horizon, slow_*, reward_EMA); feat_dim is the world model's feature size.
ActorCriticOptions actor_critic_options(const Config& config, int64_t feat_dim,
                                        int64_t action_dim, const torch::Device& device);

// Square image side from the `size` key ([64, 64]); non-square sizes are a UsageError.
int64_t image_size(const Config& config);


}  // namespace hrssm::agent
