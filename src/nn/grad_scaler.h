// Dynamic loss scaling for float16 training, with the arithmetic of torch.cuda.amp.GradScaler
// (dreamerv3-torch's tools.Optimizer holds one per network): backward runs on loss * scale, so
// that small float16 gradients do not flush to zero; the gradients are divided by the scale
// before clipping; a step whose gradient is not finite is skipped and halves the scale, and
// `growth_interval` finite steps in a row double it. Disabled (float32, bfloat16) it changes
// nothing: scale() returns the loss itself and unscale() touches no gradient.
#pragma once

#include <torch/torch.h>

#include <cstdint>
#include <nlohmann/json.hpp>
#include <vector>

namespace hrssm::nn {

// torch.cuda.amp.GradScaler's defaults, which dreamerv3-torch keeps.
struct GradScalerOptions {
  double init_scale = 65536.0;  // 2^16
  double growth_factor = 2.0;
  double backoff_factor = 0.5;
  int64_t growth_interval = 2000;
};

// What a checkpoint keeps of a scaler.
struct GradScalerState {
  double scale = 0.0;
  int64_t good_steps = 0;     // finite steps since the last change of the scale
  int64_t skipped_steps = 0;  // overflows over the run
};

// What to do with a step, decided after the backward pass (GradScaler::decide).
enum class StepVerdict {
  kStep,       // loss and gradient finite: apply the update
  kOverflow,   // the scaled float16 gradient overflowed: skip the step, the scale was halved
  kNonFinite,  // the loss itself, or an unscaled gradient, is not finite: skip, and count it
};

class GradScaler {
 public:
  explicit GradScaler(bool enabled, GradScalerOptions options = {});

  bool enabled() const { return enabled_; }
  // loss * scale when enabled; `loss` itself otherwise.
  torch::Tensor scale(const torch::Tensor& loss) const;
  // Divides every defined .grad of `params` by the scale, in place (enabled only).
  void unscale(const std::vector<torch::Tensor>& params) const;
  // The verdict on the step whose loss and (unscaled) gradient were or were not finite, and the
  // scale's update: halved on an overflow, doubled after growth_interval good steps. A gradient
  // that is not finite at a scale of 1 or less would not be finite unscaled either: kNonFinite.
  StepVerdict decide(bool loss_finite, bool grad_finite);

  double value() const { return state_.scale; }
  const GradScalerState& state() const { return state_; }
  void set_state(const GradScalerState& state) { state_ = state; }
  // The state as a checkpoint's meta holds it: {"scale", "good_steps", "skipped_steps"}.
  nlohmann::json to_json() const;
  void load_json(const nlohmann::json& j);

 private:
  bool enabled_;
  GradScalerOptions options_;
  GradScalerState state_;
};

}  // namespace hrssm::nn
