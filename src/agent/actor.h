// The actor of the DreamerV3 actor-critic (docs/spec.md §3.5): an MLP on the 1536-d feature
// whose output (..., 2A) parameterises a bounded Normal (tanh mean, sigmoid-bounded std).
#pragma once

#include <torch/torch.h>

#include "common/config.h"
#include "nn/dist.h"
#include "nn/layers.h"

namespace hrssm::agent {

struct ActorOptions {
  int64_t feat_dim = 1536;
  int64_t action_dim = 0;  // required
  int64_t layers = config_default<int64_t>("actor.layers");
  int64_t units = config_default<int64_t>("actor.units");
  double min_std = config_default<double>("actor.min_std");
  double max_std = config_default<double>("actor.max_std");
};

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
