// The training batch: what the replay samples and what the world models and agents train on.
#pragma once

#include <torch/torch.h>

namespace hrssm::replay {

// B rows of T consecutive steps (docs/spec.md §2): index t holds o_t, the action that led to o_t
// (zero at an episode start) and the reward received on arriving at o_t.
struct Batch {
  torch::Tensor image;        // uint8 (B, T, H, W, C)
  torch::Tensor action;       // float32 (B, T, A)
  torch::Tensor reward;       // float32 (B, T)
  torch::Tensor is_first;     // bool (B, T)
  torch::Tensor is_terminal;  // bool (B, T)
};

}  // namespace hrssm::replay
