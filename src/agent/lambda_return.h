// λ-returns and imagination weights of the DreamerV3 actor-critic (docs/spec.md §7.3-7.4).
//
// All tensors are time-major (H, N): H imagined states s_0..s_{H-1} for N start states.
#pragma once

#include <torch/torch.h>

namespace hrssm::agent {

// R_{H-2} = r_{H-1} + c_{H-1} v_{H-1};
// R_k = r_{k+1} + c_{k+1} ((1 - λ) v_{k+1} + λ R_{k+1}) for k = H-3..0.
// reward, cont (already including the 0.997 factor), value: (H, N). Returns (H-1, N).
// Differentiable in all inputs (dynamics backpropagation flows through them).
torch::Tensor lambda_returns(const torch::Tensor& reward, const torch::Tensor& cont,
                             const torch::Tensor& value, double lambda);

// w_0 = 1, w_k = prod_{j<k} c_j: the probability of still being in the episode at step k, which
// includes the start state's own continue and discount (docs/spec.md §11.12). (H, N) -> (H, N), detached.
torch::Tensor imagination_weights(const torch::Tensor& cont);

}  // namespace hrssm::agent
