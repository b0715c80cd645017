#include "agent/critic.h"

#include <stdexcept>

#include "nn/dist.h"

namespace hrssm::agent {
namespace {

void check_same_structure(const std::vector<torch::Tensor>& a, const std::vector<torch::Tensor>& b) {
  if (a.size() != b.size()) throw std::logic_error("soft_update: modules have different parameter counts");
  for (size_t i = 0; i < a.size(); ++i) {
    if (!a[i].sizes().equals(b[i].sizes())) throw std::logic_error("soft_update: parameter shapes differ");
  }
}

}  // namespace

void soft_update(torch::nn::Module& target, const torch::nn::Module& source, double fraction) {
  torch::NoGradGuard no_grad;
  auto dst = target.parameters();
  const auto src = source.parameters();
  check_same_structure(dst, src);
  for (size_t i = 0; i < dst.size(); ++i) dst[i].mul_(1.0 - fraction).add_(src[i], fraction);
}

void hard_update(torch::nn::Module& target, const torch::nn::Module& source) {
  torch::NoGradGuard no_grad;
  auto dst = target.parameters();
  const auto src = source.parameters();
  check_same_structure(dst, src);
  for (size_t i = 0; i < dst.size(); ++i) dst[i].copy_(src[i]);
}

torch::Tensor critic_loss(const torch::Tensor& value_logits, const torch::Tensor& returns,
                          const torch::Tensor& slow_mean, const torch::Tensor& weights,
                          double slow_weight) {
  const nn::DiscDist value(value_logits);
  torch::Tensor nll = -value.log_prob(returns.detach());
  if (slow_weight != 0.0) nll = nll - slow_weight * value.log_prob(slow_mean.detach());
  return (weights.detach() * nll).mean();
}

torch::Tensor actor_loss(const torch::Tensor& advantage, const torch::Tensor& entropy,
                         const torch::Tensor& weights, double entropy_scale) {
  return -(weights.detach() * (advantage + entropy_scale * entropy)).mean();
}

}  // namespace hrssm::agent
