#include "agent/return_normalizer.h"

namespace hrssm::agent {

ReturnNormalizerImpl::ReturnNormalizerImpl(double low, double high, double rate) : rate_(rate) {
  quantiles_ = register_buffer("quantiles", torch::tensor({low, high}, torch::kFloat32));
  values_ = register_buffer("values", torch::zeros({2}, torch::kFloat32));
}

ReturnScale ReturnNormalizerImpl::update(const torch::Tensor& returns) {
  torch::NoGradGuard no_grad;
  torch::Tensor flat = returns.detach().flatten().to(values_.scalar_type());
  if (group_) flat = group_->all_gather(flat);
  const torch::Tensor q = torch::quantile(flat, quantiles_.to(flat.device()));
  values_.mul_(1.0 - rate_).add_(q, rate_);
  return current();
}

ReturnScale ReturnNormalizerImpl::current() const {
  const torch::Tensor offset = values_[0].clone();
  const torch::Tensor scale = torch::clamp_min(values_[1] - values_[0], 1.0);
  return {offset, scale};
}

}  // namespace hrssm::agent
