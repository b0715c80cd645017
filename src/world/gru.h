// Layer-norm GRU cell of the RSSM (docs/spec.md §3.3).
#pragma once

#include <torch/torch.h>

namespace hrssm::world {

// parts = LN(Lin(cat(x, h)))  (no bias, LN eps 1e-3), split as (reset r, candidate c, update u):
// r = sigmoid(r); c = tanh(r * c); u = sigmoid(u - 1); h' = u * c + (1 - u) * h.
class LayerNormGRUCellImpl : public torch::nn::Module {
 public:
  LayerNormGRUCellImpl(int64_t input_size, int64_t hidden_size);
  torch::Tensor forward(const torch::Tensor& x, const torch::Tensor& h);  // -> h'
  // The cell after its product: the norm and the gates of parts = Lin(cat(x, h)). For callers
  // that take the product their own way (the RSSM's observe loop, nn::StepLinear).
  torch::Tensor gates(const torch::Tensor& parts, const torch::Tensor& h);  // -> h'
  int64_t hidden_size() const { return hidden_size_; }

  torch::nn::Linear linear{nullptr};
  torch::nn::LayerNorm norm{nullptr};

 private:
  int64_t hidden_size_;
};
TORCH_MODULE(LayerNormGRUCell);

}  // namespace hrssm::world
