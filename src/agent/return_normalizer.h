// Return normalisation of DreamerV3 ("RewardEMA", docs/spec.md §7.5): an EMA of the 5th and
// 95th percentiles of the λ-returns; advantages are divided by max(ema95 - ema05, 1).
#pragma once

#include <torch/torch.h>

#include "dist/group.h"

namespace hrssm::agent {

struct ReturnScale {
  torch::Tensor offset;  // 0-dim, detached: ema05
  torch::Tensor scale;   // 0-dim, detached: max(ema95 - ema05, 1)
};

// A module so that its state (the EMA) is saved with the actor-critic.
class ReturnNormalizerImpl : public torch::nn::Module {
 public:
  explicit ReturnNormalizerImpl(double low = 0.05, double high = 0.95, double rate = 0.01);
  // Folds the quantiles of `returns` (any shape, detached here) into the EMA and returns the
  // updated offset and scale. The quantiles interpolate linearly (torch.quantile's default).
  ReturnScale update(const torch::Tensor& returns);
  // The current state without updating it.
  ReturnScale current() const;
  // ema = [ema05, ema95]; starts at zeros, so early scales are 1 (docs/spec.md §11.13).
  const torch::Tensor& values() const { return values_; }
  // Data-parallel training: the quantiles are taken over the returns of every rank of `group`
  // (all-gathered), so every rank keeps the same EMA. nullptr (world size 1) = local returns.
  void set_group(dist::Group* group) { group_ = group; }

 private:
  torch::Tensor quantiles_;  // buffer [low, high]
  torch::Tensor values_;     // buffer (2,)
  double rate_;
  dist::Group* group_ = nullptr;
};
TORCH_MODULE(ReturnNormalizer);

}  // namespace hrssm::agent
