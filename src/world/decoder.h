// Image decoder of the DreamerV3 baseline (docs/spec.md §3.6).
#pragma once

#include <torch/torch.h>

#include "common/config.h"
#include "nn/layers.h"

namespace hrssm::world {

struct DecoderOptions {
  int64_t feat_dim = 1536;
  int64_t image_size = config_default<std::vector<int64_t>>("env.size").at(0);
  int64_t channels = 3;
  int64_t depth = config_default<int64_t>("encoder.depth");  // the decoder mirrors the encoder
  int64_t minres = config_default<int64_t>("encoder.minres");
  int64_t stages() const;         // log2(image_size / minres)
  int64_t in_channels() const;    // depth * 2^(stages-1), the channels at minres
};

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
