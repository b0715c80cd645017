#include "world/gru.h"

#include "nn/init.h"
#include "nn/layers.h"
#include "nn/norm.h"

namespace hrssm::world {

LayerNormGRUCellImpl::LayerNormGRUCellImpl(int64_t input_size, int64_t hidden_size)
    : hidden_size_(hidden_size) {
  linear = register_module(
      "linear",
      torch::nn::Linear(torch::nn::LinearOptions(input_size + hidden_size, 3 * hidden_size).bias(false)));
  norm = register_module("norm", nn::make_layer_norm(3 * hidden_size));
  nn::trunc_normal_init_linear(linear);
}

torch::Tensor LayerNormGRUCellImpl::forward(const torch::Tensor& x, const torch::Tensor& h) {
  return gates(nn::linear(linear, torch::cat({x, h}, -1)), h);
}

torch::Tensor LayerNormGRUCellImpl::gates(const torch::Tensor& parts, const torch::Tensor& h) {
  // The norm and the gates (header) as one op: nn/norm.h's layer_norm_gru.
  return nn::layer_norm_gru(parts, norm->weight, norm->bias, norm->options.eps(), h);
}

}  // namespace hrssm::world
