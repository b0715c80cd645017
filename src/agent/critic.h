// The critic of the DreamerV3 actor-critic (docs/spec.md §3.4, 7.1, 7.7): a twohot symlog head
// (world::DiscHead) plus a slow copy that trails it by an EMA and regularises its targets.
#pragma once

#include <torch/torch.h>

#include "world/heads.h"

namespace hrssm::agent {

using Critic = world::DiscHead;

// Parameter-wise target <- fraction * source + (1 - fraction) * target; both modules must have
// the same structure (parameters are matched by registration order). Buffers are left alone.
void soft_update(torch::nn::Module& target, const torch::nn::Module& source, double fraction);

// Copies every parameter of `source` into `target` (a deep copy at construction).
void hard_update(torch::nn::Module& target, const torch::nn::Module& source);

// mean_{k,n} w_k * ( -log p(R_k) - slow_weight * log p(slow_mean_k) ) over the critic's
// distribution on the detached features. value_logits (H-1, N, bins); returns, slow_mean,
// weights (H-1, N). Targets are detached here.
torch::Tensor critic_loss(const torch::Tensor& value_logits, const torch::Tensor& returns,
                          const torch::Tensor& slow_mean, const torch::Tensor& weights,
                          double slow_weight = 1.0);

// Dynamics-backpropagation actor loss (imag_gradient = dynamics, docs/spec.md §7.6):
// -mean_{k,n} w_k * (adv_k + entropy_scale * H_k). adv, entropy, weights (H-1, N).
torch::Tensor actor_loss(const torch::Tensor& advantage, const torch::Tensor& entropy,
                         const torch::Tensor& weights, double entropy_scale);

}  // namespace hrssm::agent
