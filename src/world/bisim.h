// Bisimulation ("SimSR") similarity loss of HRSSM (docs/spec.md §5.3, paper eq. beh_loss).
//
// Over the flattened batch x time (N = B * (T-1) rows), all N x N pairs:
//   D[i, j]     = 1 - <nz(x_i), nz(y_j)>          cosine distance of the current features
//   Dnext[i, j] = 1 - <nz(x'_i), nz(y'_j)>        the same for the next-step (prior) features
//   target      = sg(|r_i - r_j| + gamma * Dnext)
//   loss        = mean Huber_1(D - target)
// nz(v) = v / max(||v||, 1e-12). Gradient flows only through x and y as the caller passes them
// (the reference: x = online mask-branch posterior features, y = raw-branch features, which
// carry no gradient); next features, rewards and the target are always detached.
#pragma once

#include <torch/torch.h>

#include "common/fields.h"

namespace hrssm::world {

// The bisimulation keys of the config's `hrssm` block (fields named as its keys).
struct BisimOptions {
  double simsr_discount{};  // gamma
  // Reference default (false): the reward stored at index t, i.e. the one that ARRIVED with o_t
  // (docs/spec.md §11.7). true: the reward at t+1, r(s_t, a_t) in MDP indexing (corrected behaviour).
  bool simsr_reward_next{};
  // Reference default (false): pairs whose (t, t+1) transition crosses an episode start count.
  // true: rows/columns with is_first[t+1] are left out of the mean (corrected behaviour).
  bool simsr_skip_boundaries{};
  // Rewards are multiplied by this inside this loss only: 1 for DMC; the reference maps the
  // manipulation tasks' rewards onto about [0, 2] (maniskill-tasks.md §1; TaskTraits::bisim_reward_scale).
  // The key's default -1 (the task's) is resolved where the run is set up, so this one is not
  // in the visit below: the world model's field table lists it.
  double simsr_reward_scale = 1.0;
  BisimOptions();  // configs/configs.yaml's values of the three keys above
};
// hrssm.simsr_discount, simsr_reward_next, simsr_skip_boundaries (part of the hrssm block).
void visit(fields::Visitor& v, BisimOptions& o);

struct BisimTerms {
  torch::Tensor loss;         // 0-dim
  torch::Tensor distance;     // (N, N) D, differentiable
  torch::Tensor next_distance;  // (N, N) Dnext, detached
  torch::Tensor reward_distance;  // (N, N) |r_i - r_j|
  torch::Tensor target;       // (N, N) detached
};

// x, y, x_next, y_next: (B, T, F) features at every time step (the function takes x, y at
// 0..T-2 and x_next, y_next at 1..T-1); reward, is_first: (B, T). is_first may be undefined
// unless options.simsr_skip_boundaries.
BisimTerms bisim_loss(const torch::Tensor& x, const torch::Tensor& y, const torch::Tensor& x_next,
                      const torch::Tensor& y_next, const torch::Tensor& reward,
                      const torch::Tensor& is_first, const BisimOptions& options = {});

// Pairwise cosine distance 1 - <nz(a_i), nz(b_j)> of a (N, F) and b (M, F) -> (N, M).
torch::Tensor cosine_distance_matrix(const torch::Tensor& a, const torch::Tensor& b);

}  // namespace hrssm::world
