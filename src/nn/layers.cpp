#include "nn/layers.h"

#include "nn/init.h"
#include "nn/matmul.h"
#include "nn/norm.h"

namespace hrssm::nn {

torch::nn::LayerNorm make_layer_norm(int64_t n) {
  return torch::nn::LayerNorm(
      torch::nn::LayerNormOptions({n}).eps(kLayerNormEps).elementwise_affine(true));
}

torch::Tensor linear(const torch::nn::Linear& layer, const torch::Tensor& x) {
  if (x.dim() != 2 || x.size(0) != 1 || !x.is_cpu()) return linear_wt(x, layer->weight, layer->bias);
  const torch::Tensor& bias = layer->bias;
  const torch::Tensor row = x.select(0, 0);
  count_product_flops(2 * layer->weight.numel(), row, layer->weight);
  return (bias.defined() ? torch::addmv(bias, layer->weight, row) : torch::mv(layer->weight, row)).unsqueeze(0);
}

ChannelLayerNormImpl::ChannelLayerNormImpl(int64_t channels) {
  norm = register_module("norm", make_layer_norm(channels));
}

torch::Tensor ChannelLayerNormImpl::forward(const torch::Tensor& x) {
  // The encoder's and decoder's maps are channels-last in memory, so the NHWC view is already
  // contiguous rows of C channels and nn::layer_norm copies nothing.
  return nn::layer_norm(x.permute({0, 2, 3, 1}), norm->weight, norm->bias, norm->options.eps()).permute({0, 3, 1, 2});
}

torch::Tensor ChannelLayerNormImpl::forward_silu(const torch::Tensor& x) {
  return nn::layer_norm_silu(x.permute({0, 2, 3, 1}), norm->weight, norm->bias, norm->options.eps())
      .permute({0, 3, 1, 2});
}

BlockImpl::BlockImpl(int64_t in, int64_t out) {
  linear = register_module("linear", torch::nn::Linear(torch::nn::LinearOptions(in, out).bias(false)));
  norm = register_module("norm", make_layer_norm(out));
  trunc_normal_init_linear(linear);
}

torch::Tensor BlockImpl::forward(const torch::Tensor& x) { return activate(nn::linear(linear, x)); }

torch::Tensor BlockImpl::activate(const torch::Tensor& pre) {
  return nn::layer_norm_silu(pre, norm->weight, norm->bias, norm->options.eps());
}

torch::Tensor BlockImpl::forward_over_blocks(const torch::Tensor& x, const std::vector<torch::Tensor>& x_blocks) {
  return activate(linear_wt_over_blocks(x, x_blocks, linear->weight, linear->bias));
}

MLPImpl::MLPImpl(int64_t in, int64_t layers, int64_t units, int64_t out_size, double outscale) {
  blocks = register_module("blocks", torch::nn::ModuleList());
  int64_t width = in;
  for (int64_t i = 0; i < layers; ++i) {
    blocks->push_back(Block(width, units));
    width = units;
  }
  out = register_module("out", torch::nn::Linear(width, out_size));
  uniform_init(out, outscale);
}

torch::Tensor MLPImpl::forward(const torch::Tensor& x) {
  torch::Tensor h = x;
  for (const auto& block : *blocks) h = block->as<Block>()->forward(h);
  return nn::linear(out, h);
}

torch::Tensor MLPImpl::forward_over_blocks(const torch::Tensor& x, const std::vector<torch::Tensor>& x_blocks) {
  if (blocks->is_empty()) return linear_wt_over_blocks(x, x_blocks, out->weight, out->bias);
  torch::Tensor h = blocks[0]->as<Block>()->forward_over_blocks(x, x_blocks);
  for (size_t i = 1; i < blocks->size(); ++i) h = blocks[i]->as<Block>()->forward(h);
  return nn::linear(out, h);
}

}  // namespace hrssm::nn
