// Tiny HRSSM models and synthetic batches shared by the tests/world/hrssm_*_test.cpp files.
#pragma once

#include <torch/torch.h>

#include <string>

#include "world/world_model.h"

namespace hrssm::world::testing {

// 16 px images, 2 conv stages of depth 4, 4x4 latents, deter/hidden/units 16, projection 8,
// a 4x4 patch grid with 2-frame blocks.
inline WorldModelOptions tiny_options(const std::string& agent = "hrssm", int64_t action_dim = 2) {
  WorldModelOptions o;
  o.encoder.image_size = 16;
  o.encoder.depth = 4;
  o.encoder.minres = 4;
  o.rssm.action_dim = action_dim;
  o.rssm.stoch = 4;
  o.rssm.classes = 4;
  o.rssm.deter = 16;
  o.rssm.hidden = 16;
  o.heads.units = 16;
  o.heads.layers = 2;
  o.variant = Variant::from_agent(agent);
  o.projection_dim = 8;
  o.mask.patch_size = 4;
  o.mask.block_size = 2;
  o.seed = 11;
  return o;
}

inline std::unique_ptr<WorldModel> tiny_model(const std::string& agent = "hrssm", uint64_t torch_seed = 0) {
  torch::manual_seed(torch_seed);
  return std::make_unique<WorldModel>(tiny_options(agent));
}

// A random batch (B, T) of 16 px frames with an episode start inside the second row.
inline Batch tiny_batch(int64_t batch = 2, int64_t steps = 8, int64_t action_dim = 2, uint64_t seed = 5) {
  torch::manual_seed(seed);
  Batch b;
  b.image = torch::randint(0, 256, {batch, steps, 16, 16, 3}, torch::kLong).to(torch::kUInt8);
  b.action = torch::randn({batch, steps, action_dim}) * 1.5;  // some components outside [-1, 1]
  b.reward = torch::rand({batch, steps}) * 2.0;
  b.is_first = torch::zeros({batch, steps}, torch::kBool);
  b.is_first.select(1, 0).fill_(true);
  if (batch > 1 && steps > 4) b.is_first[1][steps / 2] = true;
  b.is_terminal = torch::zeros({batch, steps}, torch::kBool);
  return b;
}

}  // namespace hrssm::world::testing
