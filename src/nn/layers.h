// Building blocks shared by every network (docs/spec.md §3, 3.4).
#pragma once

#include <torch/torch.h>

namespace hrssm::nn {

// The reference uses LayerNorm eps 1e-3 everywhere (PyTorch's default would be 1e-5).
constexpr double kLayerNormEps = 1e-3;

// LayerNorm over the last axis of size n, affine (weight 1, bias 0), eps 1e-3.
torch::nn::LayerNorm make_layer_norm(int64_t n);

// LayerNorm over the channel axis of an NCHW tensor, at every pixel.
class ChannelLayerNormImpl : public torch::nn::Module {
 public:
  explicit ChannelLayerNormImpl(int64_t channels);
  torch::Tensor forward(const torch::Tensor& x);  // (N, C, H, W) -> same
  torch::nn::LayerNorm norm{nullptr};
};
TORCH_MODULE(ChannelLayerNorm);

// Linear(in -> out, no bias, trunc-normal init) -> LayerNorm(out) -> SiLU.
class BlockImpl : public torch::nn::Module {
 public:
  BlockImpl(int64_t in, int64_t out);
  torch::Tensor forward(const torch::Tensor& x);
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
  torch::nn::ModuleList blocks{nullptr};
  torch::nn::Linear out{nullptr};
};
TORCH_MODULE(MLP);

}  // namespace hrssm::nn
