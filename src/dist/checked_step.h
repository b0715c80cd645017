// What every network's update does between its backward pass and its optimiser's step: the
// data-parallel average (dist/grad_sync.h), the loss scale's removal and verdict
// (nn/grad_scaler.h), and the global-norm clip (nn/grad.h), in the order dreamerv3-torch's
// tools.Optimizer runs them (unscale_, clip_grad_norm_, scaler.step, scaler.update).
#pragma once

#include <torch/torch.h>

#include <map>
#include <string>
#include <vector>

#include "dist/grad_sync.h"
#include "nn/grad_scaler.h"

namespace hrssm::dist {

struct CheckedGradient {
  torch::Tensor norm;       // the pre-clip global norm (undefined when no parameter has a gradient)
  nn::StepVerdict verdict;  // kStep: the caller steps; otherwise it zeroes the gradient and skips
};

// After backward of scaler.scale(loss) into `params`: averages the gradient over the ranks
// (`sync`, data-parallel only; the mean loss too, so that every rank reaches the same verdict),
// unscales and clips it, and decides from the loss and the norm being finite. With loss scaling
// on, `metrics` gets <prefix>_loss_scale (the scale this step ran with) and <prefix>_overflow
// (1 when it was skipped for a float16 overflow, else 0).
CheckedGradient check_gradient(const torch::Tensor& loss, const std::vector<torch::Tensor>& params, double clip,
                               nn::GradScaler& scaler, GradAverager* sync,
                               std::map<std::string, torch::Tensor>& metrics, const std::string& prefix);

}  // namespace hrssm::dist
