// Image encoder (docs/spec.md §3.2): stride-2 k4 convs (no bias) with channel-LN and SiLU,
// doubling channels from `depth` until the spatial size is `minres`; channel-major flatten.
#pragma once

#include <torch/torch.h>

#include "common/fields.h"
#include "nn/layers.h"

namespace hrssm::world {

// The config's `encoder` block (fields named as its keys) and the input the model gives.
struct EncoderOptions {
  int64_t depth{};       // channels of the first stage
  int64_t minres{};      // spatial size at which the stack stops
  int64_t image_size{};  // not a config key: square input side from env.size (world_model_options)
  int64_t channels = 3;  // RGB
  EncoderOptions();      // configs/configs.yaml's values
  int64_t stages() const;      // log2(image_size / minres)
  int64_t out_channels() const;  // depth * 2^(stages-1)
  int64_t embed_dim() const;   // out_channels * minres^2 (4096 at paper size)
};
void visit(fields::Visitor& v, EncoderOptions& o);

// log2(image_size / minres): the stride-2 stages from image_size down to minres (UsageError
// unless that ratio is a power of two).
int64_t conv_stages(int64_t image_size, int64_t minres);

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
