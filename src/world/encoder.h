// Image encoder (docs/spec.md §3.2): stride-2 k4 convs (no bias) with channel-LN and SiLU,
// doubling channels from `depth` until the spatial size is `minres`; channel-major flatten.
#pragma once

#include <torch/torch.h>

#include "common/config.h"
#include "nn/layers.h"

namespace hrssm::world {

struct EncoderOptions {
  int64_t image_size = config_default<std::vector<int64_t>>("env.size").at(0);  // square input, power of two
  int64_t channels = 3;
  int64_t depth = config_default<int64_t>("encoder.depth");
  int64_t minres = config_default<int64_t>("encoder.minres");
  int64_t stages() const;      // log2(image_size / minres)
  int64_t out_channels() const;  // depth * 2^(stages-1)
  int64_t embed_dim() const;   // out_channels * minres^2 (4096 at paper size)
};

class ConvEncoderImpl : public torch::nn::Module {
 public:
  explicit ConvEncoderImpl(const EncoderOptions& options = {});
  // (..., H, W, C) float in [-0.5, 0.5] -> (..., embed_dim)
  torch::Tensor forward(const torch::Tensor& image);
  // The last conv stage's activations (after its LayerNorm and SiLU) of (..., H, W, C) images:
  // (N, out_channels, minres, minres) with N the product of the leading axes. forward() is its
  // channel-major flatten; Grad-CAM (`hrssm saliency`) differentiates with respect to it.
  torch::Tensor feature_map(const torch::Tensor& image);
  const EncoderOptions& options() const { return options_; }

  torch::nn::ModuleList convs{nullptr};  // Conv2d
  torch::nn::ModuleList norms{nullptr};  // nn::ChannelLayerNorm

 private:
  EncoderOptions options_;
};
TORCH_MODULE(ConvEncoder);

}  // namespace hrssm::world
