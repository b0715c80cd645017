#include "nn/grad_scaler.h"

namespace hrssm::nn {

GradScaler::GradScaler(bool enabled, GradScalerOptions options) : enabled_(enabled), options_(options) {
  state_.scale = enabled ? options.init_scale : 1.0;
}

torch::Tensor GradScaler::scale(const torch::Tensor& loss) const { return enabled_ ? loss * state_.scale : loss; }

void GradScaler::unscale(const std::vector<torch::Tensor>& params) const {
  if (!enabled_) return;
  const double inverse = 1.0 / state_.scale;  // as torch's unscale_: a multiply by the reciprocal
  for (const auto& p : params)
    if (p.grad().defined()) p.grad().mul_(inverse);
}

StepVerdict GradScaler::decide(bool loss_finite, bool grad_finite) {
  if (!loss_finite) return StepVerdict::kNonFinite;
  if (grad_finite) {
    if (enabled_ && ++state_.good_steps >= options_.growth_interval) {
      state_.scale *= options_.growth_factor;
      state_.good_steps = 0;
    }
    return StepVerdict::kStep;
  }
  if (!enabled_ || state_.scale <= 1.0) return StepVerdict::kNonFinite;
  state_.scale *= options_.backoff_factor;
  state_.good_steps = 0;
  ++state_.skipped_steps;
  return StepVerdict::kOverflow;
}

nlohmann::json GradScaler::to_json() const {
  return {{"scale", state_.scale}, {"good_steps", state_.good_steps}, {"skipped_steps", state_.skipped_steps}};
}

void GradScaler::load_json(const nlohmann::json& j) {
  state_ = {j.at("scale").get<double>(), j.at("good_steps").get<int64_t>(), j.at("skipped_steps").get<int64_t>()};
}

}  // namespace hrssm::nn
