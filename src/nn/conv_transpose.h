// Transposed convolution k4 / stride 2 / padding 1 computed as a sub-pixel convolution.
//
// Why: LibTorch's CPU backward of conv_transpose2d is far slower than its forward (it takes a
// slow im2col path), which made the decoder dominate a training step. The same map is a 2x2
// stride-1 convolution (padding 1) producing the 4 output phases as channels, each phase read
// shifted by its offset and interleaved into the output; its backward uses the fast convolution
// kernels. Each kernel tap is used once, so it does the transposed convolution's multiply-adds
// (plus one border row and column), not the 9/4 of them a 3x3 window with zero taps would. The
// parameters stay in the ConvTranspose2d layout (in, out, 4, 4), so initialisation and parameter
// counts are unchanged.
#pragma once

#include <torch/torch.h>

namespace hrssm::nn {

// Same result as torch::conv_transpose2d(x, weight, bias, stride 2, padding 1) for a 4x4
// kernel: (N, in, H, W) -> (N, out, 2H, 2W). bias may be undefined.
torch::Tensor conv_transpose_k4s2p1(const torch::Tensor& x, const torch::Tensor& weight,
                                    const torch::Tensor& bias);

}  // namespace hrssm::nn
