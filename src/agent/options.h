// Config -> option structs of the world model and the actor-critic (docs/spec.md §1.1).
#pragma once

#include <torch/torch.h>

#include "agent/actor_critic.h"
#include "common/config.h"
#include "world/world_model.h"

namespace hrssm::agent {

// The world model of `agent` (an agent name, see world/variant.h) from the config keys:
// networks (dyn_*, units, *_layers, cnn_depth, minres, size), optimiser (model_lr, opt_eps,
// grad_clip, weight_decay), precision, grad_heads, the KL and loss scales, and the HRSSM keys
// (world/hrssm_config.h).
world::WorldModelOptions world_model_options(const Config& config, const std::string& agent,
                                             int64_t action_dim, const torch::Device& device);

// The actor-critic from the config keys (actor_*, value_*, discount, discount_lambda,
// imag_horizon, slow_*, reward_EMA); feat_dim is the world model's feature size.
ActorCriticOptions actor_critic_options(const Config& config, int64_t feat_dim,
                                        int64_t action_dim, const torch::Device& device);

// Square image side from the `size` key ([64, 64]); non-square sizes are a UsageError.
int64_t image_size(const Config& config);

// Throws UsageError for config values this implementation does not provide (e.g.
// actor_dist other than normal, imag_gradient other than dynamics).
void check_supported(const Config& config);

}  // namespace hrssm::agent
