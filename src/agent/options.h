// The config's actor, critic and behavior blocks -> the actor-critic's options (docs/spec.md
// §1.1); the world model reads its own blocks (world/world_config.h).
#pragma once

#include <torch/torch.h>

#include "agent/actor_critic.h"
#include "common/config.h"

namespace hrssm::agent {

// The config's `behavior` block: imagination (horizon, discount, lambda, sampling, return
// normalisation) and acting (posterior sampling, action noise).
struct BehaviorSettings {
  double discount = 0, lambda = 0;
  int64_t horizon = 0;
  bool imag_sample = true, return_normalization = true, collect_dyn_sample = true;
  double expl_amount = 0, eval_noise = 0;  // std of Gaussian noise on training / evaluation actions
};
BehaviorSettings behavior_settings(const Config& config);

// The actor-critic from the actor, critic and behavior blocks; feat_dim is the world model's
// feature size.
ActorCriticOptions actor_critic_options(const Config& config, int64_t feat_dim,
                                        int64_t action_dim, const torch::Device& device);

}  // namespace hrssm::agent
