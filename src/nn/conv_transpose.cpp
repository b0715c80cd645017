#include "nn/conv_transpose.h"

#include <vector>

#include "nn/matmul.h"

namespace hrssm::nn {
namespace {

// Output phase a (0/1: even or odd output row) and tap t (0/1) of its 2x2 window read kernel
// row 3 - a - 2t: output row 2i + a takes input rows i - 1 + a + t, and a transposed
// convolution with stride 2 and padding 1 maps input row x to output row 2x - 1 + k. The same
// holds for columns. Each of the 16 kernel taps is used by exactly one (phase, tap) pair.
torch::Tensor phase_tap_index(const torch::Device& device) {
  return torch::tensor(std::vector<int64_t>{3, 1, 2, 0}, torch::kLong).to(device);  // (a, t) = 00, 01, 10, 11
}

// The phase map C (N, 4 * out, H + 1, W + 1), channel 4o + 2a + b, seen as (N, out, a, b, H, W)
// with phase (a, b) shifted by (a, b): element (n, o, a, b, i, j) is C[n, 4o + 2a + b, i + a, j + b].
// Every C element is read at most once (the border rows and columns a phase does not need are
// skipped).
torch::Tensor phase_view(const torch::Tensor& c, int64_t h, int64_t w) {
  const auto s = c.strides();
  return c.as_strided({c.size(0), c.size(1) / 4, 2, 2, h, w},
                      {s[0], 4 * s[1], 2 * s[1] + s[2], s[1] + s[3], s[2], s[3]}, c.storage_offset());
}

// Y[n, o, 2i + a, 2j + b] = C[n, 4o + 2a + b, i + a, j + b]: one strided copy each way, into an
// output that is channels-last in memory like the decoder's other maps (nn::ChannelLayerNorm reads
// its NHWC rows without a copy).
struct InterleavePhases : public torch::autograd::Function<InterleavePhases> {
  static torch::Tensor forward(torch::autograd::AutogradContext* ctx, const torch::Tensor& c) {
    const int64_t n = c.size(0), out = c.size(1) / 4, h = c.size(2) - 1, w = c.size(3) - 1;
    torch::Tensor y = torch::empty({n, 2 * h, 2 * w, out}, c.options());
    y.view({n, h, 2, w, 2, out}).copy_(phase_view(c, h, w).permute({0, 4, 2, 5, 3, 1}));
    ctx->saved_data["c_sizes"] = c.sizes();
    ctx->saved_data["c_strides"] = c.strides();
    return y.permute({0, 3, 1, 2});
  }

  static torch::autograd::variable_list backward(torch::autograd::AutogradContext* ctx,
                                                 torch::autograd::variable_list grads) {
    const torch::Tensor& dy = grads[0];  // (N, out, 2H, 2W)
    const int64_t n = dy.size(0), out = dy.size(1), h = dy.size(2) / 2, w = dy.size(3) / 2;
    // dC in C's layout (the convolution's backward is fastest in the layout of its forward);
    // the borders no phase reads stay zero.
    const auto sizes = ctx->saved_data["c_sizes"].toIntVector();
    const auto strides = ctx->saved_data["c_strides"].toIntVector();
    torch::Tensor dc = torch::empty_strided(sizes, strides, dy.options()).zero_();
    phase_view(dc, h, w).copy_(dy.view({n, out, h, 2, w, 2}).permute({0, 1, 3, 5, 2, 4}));
    return {dc};
  }
};

}  // namespace

torch::Tensor conv_transpose_k4s2p1(const torch::Tensor& x, const torch::Tensor& weight,
                                    const torch::Tensor& bias) {
  TORCH_CHECK(weight.dim() == 4 && weight.size(2) == 4 && weight.size(3) == 4,
              "conv_transpose_k4s2p1 needs a (in, out, 4, 4) kernel");
  // The sub-pixel form is for LibTorch's slow CPU backward; a GPU has cuDNN's transposed
  // convolution (and the form's index tensor would be a host-to-device copy per call).
  if (!x.is_cpu()) {
    // Each input pixel's in channels reach 16 output taps of each of the out channels.
    count_product_flops(2 * x.numel() * weight.size(1) * 16, x, weight);
    return torch::conv_transpose2d(x, weight, bias, /*stride=*/2, /*padding=*/1);
  }
  const int64_t in = weight.size(0), out = weight.size(1);
  const torch::Tensor idx = phase_tap_index(weight.device());
  // Reorder both kernel axes into (phase, tap) pairs: (c, o, a, t, b, u).
  const torch::Tensor k = weight.index_select(2, idx).index_select(3, idx).view({in, out, 2, 2, 2, 2});
  const torch::Tensor kernel = k.permute({1, 2, 4, 0, 3, 5}).reshape({out * 4, in, 2, 2});
  const torch::Tensor phase_bias = bias.defined() ? bias.repeat_interleave(4) : torch::Tensor();
  // A 2x2 window over the input padded by one on each side: window j covers input rows j - 1
  // and j, which is what output phase a of input row j - a needs. (H + 1) x (W + 1) windows, 4
  // taps each: 4/9 of the multiply-adds of a 3x3 window with 5 of its 9 taps zero.
  const torch::Tensor phases = conv2d(x, kernel, phase_bias, /*stride=*/1, /*padding=*/1);
  return InterleavePhases::apply(phases);
}

}  // namespace hrssm::nn
