// The config's actor, critic and behavior blocks -> the actor-critic's options (docs/spec.md
// §1.1), read through the structs' field tables (common/fields.h); the world model reads its own
// blocks (world/world_config.h).
#pragma once

#include <torch/torch.h>

#include "agent/actor_critic.h"
#include "common/config.h"

namespace hrssm::agent {

// The `behavior` block; UsageError for values out of range.
BehaviorSettings behavior_settings(const Config& config);

// The actor-critic from the actor, critic and behavior blocks; feat_dim is the world model's
// feature size. UsageError for values out of range.
ActorCriticOptions actor_critic_options(const Config& config, int64_t feat_dim,
                                        int64_t action_dim, const torch::Device& device);

}  // namespace hrssm::agent
