#include "nn/grad_cam.h"

#include <stdexcept>

namespace hrssm::nn {

torch::Tensor grad_cam(const torch::Tensor& activations, const torch::Tensor& gradients) {
  if (activations.dim() != 4 || !activations.sizes().equals(gradients.sizes()))
    throw std::invalid_argument("grad_cam: activations and gradients must both be (N, C, h, w)");
  const torch::Tensor alpha = gradients.mean({2, 3}, /*keepdim=*/true);  // (N, C, 1, 1)
  return torch::relu((alpha * activations).sum(1));
}

torch::Tensor grad_cam_of(const torch::Tensor& activations, const torch::Tensor& target) {
  torch::AutoGradMode enable(true);
  // allow_unused: a head that ignores its input (no path to A) is a valid, all-zero answer.
  const torch::Tensor g = torch::autograd::grad({target.sum()}, {activations}, /*grad_outputs=*/{},
                                                /*retain_graph=*/false, /*create_graph=*/false,
                                                /*allow_unused=*/true)[0];
  const torch::Tensor a = activations.detach();
  return grad_cam(a, g.defined() ? g : torch::zeros_like(a));
}

torch::Tensor upsample_and_normalise(const torch::Tensor& maps, int64_t height, int64_t width) {
  namespace F = torch::nn::functional;
  const torch::Tensor up = F::interpolate(maps.unsqueeze(1), F::InterpolateFuncOptions()
                                                                 .size(std::vector<int64_t>{height, width})
                                                                 .mode(torch::kBilinear)
                                                                 .align_corners(false))
                               .squeeze(1);
  const torch::Tensor peak = up.amax({1, 2}, /*keepdim=*/true);
  // where() instead of a host-side test keeps this free of device syncs.
  return torch::where(peak > 0, up / peak.clamp_min(1e-30), torch::zeros_like(up));
}

}  // namespace hrssm::nn
