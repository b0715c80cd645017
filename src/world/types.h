// Latent state and training batch of the world models (docs/spec.md §2, 3.3).
#pragma once

#include <torch/torch.h>

#include <vector>

#include "replay/batch.h"

namespace hrssm::world {

// RSSM state. Leading axes are batch axes: (B, ...) for one step, (B, T, ...) for sequences.
struct State {
  torch::Tensor stoch;  // (..., S, K) one-hot (straight-through gradient)
  torch::Tensor deter;  // (..., D)
  torch::Tensor logit;  // (..., S, K) logits of the distribution stoch was drawn from

  // Index `i` along batch axis `dim` of every field (dim counts from the front).
  State select(int64_t dim, int64_t i) const;
  // Rows along axis 0 picked by an index tensor.
  State index_rows(const torch::Tensor& rows) const;
  State detach() const;
  // Merge the leading axes [0, end_dim] into one: (B, T, ...) -> (B*T, ...) for end_dim = 1.
  State flatten_batch(int64_t end_dim = 1) const;
  // Split the leading axis back into `sizes`, e.g. (B*T, ...) -> (B, T, ...).
  State unflatten_batch(at::IntArrayRef sizes) const;
  static State stack(const std::vector<State>& states, int64_t dim);
};

// cat(flatten(stoch), deter) along the last axis: (..., S*K + D) (1536 at paper size).
torch::Tensor feat(const State& state);

// The replay's batch type is the world models' (one definition: replay/batch.h).
using replay::Batch;

// A reproducible random batch of the replay layout (`hrssm debug dump-step --synthetic` and the
// dump-step regression test): uniform uint8 images, actions in [-1.5, 1.5] (the RSSM rescales
// them), rewards in [0, 2], episode starts at t = 0 and in the middle of the second sequence
// (zero action and reward there), no terminals. Draws from Rng(seed).fork("dump_batch").
Batch synthetic_batch(int64_t B, int64_t T, int64_t A, int64_t size, uint64_t seed);

// The batch on the model's device, as the networks consume it.
struct ModelInput {
  torch::Tensor image;     // float32 (B, T, H, W, 3), image/255 - 0.5 in [-0.5, 0.5]
  torch::Tensor action;    // float32 (B, T, A)
  torch::Tensor reward;    // float32 (B, T)
  torch::Tensor cont;      // float32 (B, T), 1 - is_terminal
  torch::Tensor is_first;  // bool (B, T)
};

// uint8 image -> float image/255 - 0.5 (moved to `device` before the conversion).
torch::Tensor preprocess_image(const torch::Tensor& image_uint8, const torch::Device& device);
ModelInput preprocess(const Batch& batch, const torch::Device& device);

}  // namespace hrssm::world
