#include "world/ema.h"

#include <string>

namespace hrssm::world {

EmaTarget::EmaTarget(const torch::nn::Module& online, torch::nn::Module& target) {
  const auto from = online.named_parameters(/*recurse=*/true);
  const auto to = target.named_parameters(/*recurse=*/true);
  TORCH_CHECK(from.size() == to.size(), "EMA target: ", to.size(), " parameters, online has ", from.size());
  for (size_t i = 0; i < from.size(); ++i) {
    const auto& a = from[i];
    const auto& b = to[i];
    TORCH_CHECK(a.key() == b.key() && a.value().sizes() == b.value().sizes(), "EMA target: parameter ", i,
                " is ", b.key(), b.value().sizes(), ", online has ", a.key(), a.value().sizes());
    online_.push_back(a.value());
    target_.push_back(b.value());
    b.value().set_requires_grad(false);
  }
  for (const auto& p : online_) scratch_.push_back(torch::empty_like(p));
  copy();
}

void EmaTarget::copy() {
  torch::NoGradGuard no_grad;
  for (size_t i = 0; i < target_.size(); ++i) target_[i].copy_(online_[i]);
}

void EmaTarget::update(double tau) {
  torch::NoGradGuard no_grad;
  // Three separately rounded operations, exactly as the reference's
  // `tau * param + (1 - tau) * target` (an add with alpha could fuse into one FMA and differ in
  // the last bit).
  for (size_t i = 0; i < online_.size(); ++i) scratch_[i].copy_(online_[i]);
  at::_foreach_mul_(scratch_, tau);
  at::_foreach_mul_(target_, 1.0 - tau);
  at::_foreach_add_(target_, scratch_);
}

}  // namespace hrssm::world
