// Exponential-moving-average targets (docs/spec.md §5.2, 11.3): after every world-model step
// target <- (1 - tau) * target + tau * online, over ALL parameters of the module (GRU, norms,
// heads, the learned initial state W, the projection), matched by registration order.
#pragma once

#include <torch/torch.h>

#include <vector>

namespace hrssm::world {

class EmaTarget {
 public:
  // Pairs the parameters of two modules of identical structure (checked: same names, same
  // shapes), copies online -> target and freezes the target (requires_grad false).
  EmaTarget(const torch::nn::Module& online, torch::nn::Module& target);

  // target = tau * online + (1 - tau) * target, the reference's soft_update_params arithmetic.
  void update(double tau);
  // target = online (exact copy).
  void copy();

  const std::vector<torch::Tensor>& online() const { return online_; }
  const std::vector<torch::Tensor>& target() const { return target_; }

 private:
  std::vector<torch::Tensor> online_, target_;
  std::vector<torch::Tensor> scratch_;  // tau * online, preallocated (no allocation per step)
};

}  // namespace hrssm::world
