#include "nn/grad.h"

namespace hrssm::nn {

torch::Tensor clip_grad_norm(const std::vector<torch::Tensor>& params, double max_norm) {
  std::vector<torch::Tensor> grads;
  grads.reserve(params.size());
  for (const auto& p : params) {
    if (p.grad().defined()) grads.push_back(p.grad());
  }
  if (grads.empty()) return {};
  std::vector<torch::Tensor> norms;
  norms.reserve(grads.size());
  for (const auto& g : grads) norms.push_back(g.norm(2));
  torch::Tensor total = torch::stack(norms).norm(2);
  // Multiplying by a clamped coefficient (instead of branching on it) avoids a host sync.
  torch::Tensor coef = torch::clamp_max(max_norm / (total + 1e-6), 1.0);
  for (auto& g : grads) g.mul_(coef);
  return total;
}

bool all_finite(const std::vector<torch::Tensor>& tensors) {
  std::vector<torch::Tensor> flags;
  for (const auto& t : tensors)
    if (t.defined()) flags.push_back(torch::isfinite(t.detach()).all());
  return flags.empty() || torch::stack(flags).all().item<bool>();
}

std::vector<bool> finite_each(const std::vector<torch::Tensor>& tensors) {
  std::vector<torch::Tensor> flags;
  for (const auto& t : tensors)
    if (t.defined()) flags.push_back(torch::isfinite(t.detach()).all());
  std::vector<bool> out(tensors.size(), true);
  if (flags.empty()) return out;
  const torch::Tensor host = torch::stack(flags).cpu();
  const bool* read = host.data_ptr<bool>();
  for (size_t i = 0, k = 0; i < tensors.size(); ++i)
    if (tensors[i].defined()) out[i] = read[k++];
  return out;
}

}  // namespace hrssm::nn
