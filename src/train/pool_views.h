// Tensor views (no copy) of an env pool's observation buffers, in the layout Agent::policy takes;
// the agent moves them to its device. Shared by the driver, evaluation and the probe.
#pragma once

#include <torch/torch.h>

#include "env/env_pool.h"

namespace hrssm::train {

// (envs, H, W, 3) uint8 frames of every env.
inline torch::Tensor image_view(env::EnvPool& envs) {
  const auto& cfg = envs.env(0).config();
  return torch::from_blob(const_cast<uint8_t*>(envs.images().data()), {envs.size(), cfg.height, cfg.width, 3},
                          torch::kUInt8);
}

// (envs) uint8 is_first flags.
inline torch::Tensor first_view(env::EnvPool& envs) {
  return torch::from_blob(const_cast<uint8_t*>(envs.is_first().data()), {envs.size()}, torch::kUInt8);
}

}  // namespace hrssm::train
