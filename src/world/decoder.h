// Image decoder of the DreamerV3 baseline (docs/spec.md §3.6).
#pragma once

#include <torch/torch.h>

#include "common/fields.h"
#include "nn/layers.h"

namespace hrssm::world {

// The decoder mirrors the encoder: depth and minres default to the `encoder` block's; the
// world model copies the encoder's sizes into the other members.
struct DecoderOptions {
  int64_t depth{};       // channels into the last (RGB) deconv, doubling per stage above it
  int64_t minres{};      // spatial size the first deconv starts from
  int64_t feat_dim = 1536;  // not a config key: the RSSM feature size
  int64_t image_size{};  // not a config key: the encoder's
  int64_t channels = 3;  // RGB
  DecoderOptions();      // configs/configs.yaml's encoder.depth and encoder.minres
  int64_t stages() const;         // log2(image_size / minres)
  int64_t in_channels() const;    // depth * 2^(stages-1), the channels at minres
};
// Lists encoder.depth and encoder.minres: the world model's field table reads them for the
// encoder, so it does not include this one.
void visit(fields::Visitor& v, DecoderOptions& o);

class ConvDecoderImpl : public torch::nn::Module {
 public:
  explicit ConvDecoderImpl(const DecoderOptions& options = {});
  // (..., feat_dim) -> (..., H, W, C): the predicted mean of the preprocessed image.
  torch::Tensor forward(const torch::Tensor& feat);
  const DecoderOptions& options() const { return options_; }

  torch::nn::Linear linear{nullptr};
  torch::nn::ModuleList deconvs{nullptr};  // ConvTranspose2d; the last keeps PyTorch default init
  torch::nn::ModuleList norms{nullptr};    // nn::ChannelLayerNorm, one per deconv but the last

 private:
  DecoderOptions options_;
};
TORCH_MODULE(ConvDecoder);

// MSE "distribution" loss: sum over (H, W, C) of the squared error -> (...).
torch::Tensor image_nll(const torch::Tensor& predicted, const torch::Tensor& target);

}  // namespace hrssm::world
