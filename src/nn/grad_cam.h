// Grad-CAM (Selvaraju et al. 2017, "Grad-CAM: Visual Explanations from Deep Networks via
// Gradient-based Localization"): which positions of a conv feature map a scalar output depends
// on. For activations A (C, h, w) and the gradient dy/dA of a target y:
//   alpha_k = mean over the h*w positions of dy/dA_k     (how much channel k matters to y)
//   map     = ReLU(sum_k alpha_k A_k)                     (h, w)
// Pure tensor functions: the caller decides what A and y are (the saliency command uses the
// acting encoder's last conv stage and the reward or value prediction).
#pragma once

#include <torch/torch.h>

namespace hrssm::nn {

// activations, gradients (N, C, h, w) -> maps (N, h, w), >= 0.
torch::Tensor grad_cam(const torch::Tensor& activations, const torch::Tensor& gradients);

// Grad-CAM of `target` (N) with respect to `activations` (N, C, h, w), which must require grad
// and be in target's graph. Each sample's map is that of its own target: the gradient of the sum
// is per-sample because the samples of a batch do not interact. Only dy/dA is computed
// (torch::autograd::grad), so no parameter's .grad is touched. A target that does not depend on
// the activations gives all-zero maps.
torch::Tensor grad_cam_of(const torch::Tensor& activations, const torch::Tensor& target);

// maps (N, h, w) -> (N, height, width): bilinear (half-pixel centres, align_corners=false), then
// each map divided by its maximum so it spans [0, 1]. Dividing by the maximum rather than
// stretching min..max keeps "uniformly important" distinguishable from "one spot"; an all-zero
// map (nothing matters, e.g. an untrained zero-initialised head) stays zero.
torch::Tensor upsample_and_normalise(const torch::Tensor& maps, int64_t height, int64_t width);

}  // namespace hrssm::nn
