#include "nn/conv_transpose.h"

namespace hrssm::nn {
namespace {

// For output phase a (0/1) and 3x3 tap t (input offset t-1), the 4x4 kernel index
// a + 3 - 2t when it lies in [0, 3], else 4 (a zero slot appended to the kernel).
torch::Tensor phase_tap_index(const torch::Device& device) {
  std::vector<int64_t> idx;
  for (int64_t a = 0; a < 2; ++a) {
    for (int64_t t = 0; t < 3; ++t) {
      const int64_t k = a + 3 - 2 * t;
      idx.push_back(k >= 0 && k <= 3 ? k : 4);
    }
  }
  return torch::tensor(idx, torch::kLong).to(device);
}

}  // namespace

torch::Tensor conv_transpose_k4s2p1(const torch::Tensor& x, const torch::Tensor& weight,
                                    const torch::Tensor& bias) {
  TORCH_CHECK(weight.dim() == 4 && weight.size(2) == 4 && weight.size(3) == 4,
              "conv_transpose_k4s2p1 needs a (in, out, 4, 4) kernel");
  const int64_t in = weight.size(0), out = weight.size(1);
  const torch::Tensor idx = phase_tap_index(weight.device());
  // Pad both kernel axes with a zero slot, then gather (phase, tap) pairs on each axis.
  const torch::Tensor padded = torch::constant_pad_nd(weight, {0, 1, 0, 1});  // (in, out, 5, 5)
  const torch::Tensor k = padded.index_select(2, idx)
                              .view({in, out, 2, 3, 5})
                              .index_select(4, idx)
                              .view({in, out, 2, 3, 2, 3});  // (c, o, a, t, b, u)
  const torch::Tensor kernel = k.permute({1, 2, 4, 0, 3, 5}).reshape({out * 4, in, 3, 3});
  const torch::Tensor phase_bias = bias.defined() ? bias.repeat_interleave(4) : torch::Tensor();
  const torch::Tensor phases = torch::conv2d(x, kernel, phase_bias, /*stride=*/1, /*padding=*/1);
  // Channel o*4 + a*2 + b holds output pixel (2i + a, 2j + b) of channel o.
  return torch::pixel_shuffle(phases, 2);
}

}  // namespace hrssm::nn
