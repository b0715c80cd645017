// Global-norm gradient clipping without a host synchronisation (docs/spec.md §13).
#pragma once

#include <torch/torch.h>

#include <vector>

namespace hrssm::nn {

// Same arithmetic as torch.nn.utils.clip_grad_norm_ (L2, coefficient max_norm/(norm+1e-6)
// clamped at 1), over the parameters that have a gradient. Returns the norm BEFORE clipping
// as a 0-dim tensor on the parameters' device (no .item(), so no device sync). Returns an
// undefined tensor when no parameter has a gradient.
torch::Tensor clip_grad_norm(const std::vector<torch::Tensor>& params, double max_norm);

// Whether every element of every defined tensor is finite (undefined tensors are skipped).
// Reads one bool back from the device: the price of never applying a NaN or Inf update.
bool all_finite(const std::vector<torch::Tensor>& tensors);
// For each tensor, whether all its elements are finite (an undefined tensor counts as finite),
// read back from the device together in one copy.
std::vector<bool> finite_each(const std::vector<torch::Tensor>& tensors);

}  // namespace hrssm::nn
