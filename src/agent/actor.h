// The actor of the DreamerV3 actor-critic (docs/spec.md §3.5): an MLP on the 1536-d feature
// whose output (..., 2A) parameterises a bounded Normal (tanh mean, sigmoid-bounded std).
#pragma once

#include <torch/torch.h>

#include "common/fields.h"
#include "nn/dist.h"
#include "nn/layers.h"

namespace hrssm::agent {

// The config's `actor` block (fields named as its keys) and the sizes the world model gives.
struct ActorOptions {
  int64_t feat_dim = 1536;
  int64_t action_dim = 0;  // required
  int64_t layers{}, units{};
  double min_std{}, max_std{};
  // The actor-critic's: entropy bonus scale, Adam learning rate and epsilon, gradient norm clip.
  double entropy{}, lr{}, eps{}, grad_clip{};
  ActorOptions();  // configs/configs.yaml's values
};
void visit(fields::Visitor& v, ActorOptions& o);

class ActorImpl : public torch::nn::Module {
 public:
  explicit ActorImpl(const ActorOptions& options);
  // Raw head output (..., 2A): mean and std pre-activations.
  torch::Tensor forward(const torch::Tensor& feat);
  // The action distribution at `feat` (..., feat_dim).
  nn::ActorNormal dist(const torch::Tensor& feat);
  const ActorOptions& options() const { return options_; }

  nn::MLP mlp{nullptr};  // Blocks of width `units`, output layer uniform_init(1.0)

 private:
  ActorOptions options_;
};
TORCH_MODULE(Actor);

}  // namespace hrssm::agent
