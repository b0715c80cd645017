// Building blocks shared by every network (docs/spec.md §3, 3.4).
#pragma once

#include <torch/torch.h>

namespace hrssm::nn {

// The reference uses LayerNorm eps 1e-3 everywhere (PyTorch's default would be 1e-5).
constexpr double kLayerNormEps = 1e-3;

// LayerNorm over the last axis of size n, affine (weight 1, bias 0), eps 1e-3.
torch::nn::LayerNorm make_layer_norm(int64_t n);

// layer(x), its product through nn::linear_wt (oneDNN or LibTorch, nn/matmul.h). One row on the
// CPU (an acting step of one env; the learned initial state) runs as a matrix-vector product,
// because OpenBLAS's sgemm packs the whole weight matrix on every call, which costs more than the
// product of a single row. The same sums in another order: equal to the layer's own product
// within float noise.
// With and without gradient alike, so `hrssm saliency` (which differentiates) and `hrssm eval`
// (which does not) still act identically.
torch::Tensor linear(const torch::nn::Linear& layer, const torch::Tensor& x);

// LayerNorm over the channel axis of an NCHW tensor, at every pixel.
class ChannelLayerNormImpl : public torch::nn::Module {
 public:
  explicit ChannelLayerNormImpl(int64_t channels);
  torch::Tensor forward(const torch::Tensor& x);  // (N, C, H, W) -> same
  // silu(forward(x)) as one op (nn::layer_norm_silu), as every conv stage of the encoder and
  // decoder uses it: SiLU's own backward on these maps was the slowest op of a small-batch step
  // (docs/changelog.md, "Training step").
  torch::Tensor forward_silu(const torch::Tensor& x);
  torch::nn::LayerNorm norm{nullptr};
};
TORCH_MODULE(ChannelLayerNorm);

// Linear(in -> out, no bias, trunc-normal init) -> LayerNorm(out) -> SiLU.
class BlockImpl : public torch::nn::Module {
 public:
  BlockImpl(int64_t in, int64_t out);
  torch::Tensor forward(const torch::Tensor& x);
  // The block after its product: LayerNorm + SiLU of pre = the linear layer's output. For callers
  // that take the product their own way (the RSSM's observe loop, nn::StepLinear).
  torch::Tensor activate(const torch::Tensor& pre);
  // forward(x) with x's rows stacked from x_blocks, which the weight's gradient reads instead of
  // x (nn::linear_wt_over_blocks): x need not outlive the forward.
  torch::Tensor forward_over_blocks(const torch::Tensor& x, const std::vector<torch::Tensor>& x_blocks);
  torch::nn::Linear linear{nullptr};
  torch::nn::LayerNorm norm{nullptr};
};
TORCH_MODULE(Block);

// `layers` Blocks of width `units`, then Linear(units -> out, bias) initialised with
// uniform_init(outscale) (outscale 0: an all-zero output layer).
class MLPImpl : public torch::nn::Module {
 public:
  MLPImpl(int64_t in, int64_t layers, int64_t units, int64_t out, double outscale);
  torch::Tensor forward(const torch::Tensor& x);  // (..., in) -> (..., out)
  // forward(x) with x's rows stacked from x_blocks, which the first layer's weight gradient
  // reads instead of x (Block::forward_over_blocks).
  torch::Tensor forward_over_blocks(const torch::Tensor& x, const std::vector<torch::Tensor>& x_blocks);
  torch::nn::ModuleList blocks{nullptr};
  torch::nn::Linear out{nullptr};
};
TORCH_MODULE(MLP);

}  // namespace hrssm::nn
