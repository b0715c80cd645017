// Prediction heads on the 1536-d feature (docs/spec.md §3.4).
#pragma once

#include <torch/torch.h>

#include "common/fields.h"
#include "nn/dist.h"
#include "nn/layers.h"

namespace hrssm::world {

// The config's `heads` block (fields named as its keys) and the input size the model gives.
struct HeadOptions {
  int64_t units{};    // units per hidden layer
  int64_t layers{};   // hidden layers
  int64_t in = 1536;  // not a config key: the RSSM feature size, filled by the model
  HeadOptions();      // configs/configs.yaml's values
};
void visit(fields::Visitor& v, HeadOptions& o);

// MLP -> 255 logits (output layer all-zero), DiscDist. Reward head and critic.
class DiscHeadImpl : public torch::nn::Module {
 public:
  explicit DiscHeadImpl(const HeadOptions& options = {}, double outscale = 0.0);
  torch::Tensor forward(const torch::Tensor& feat);  // logits (..., 255)
  // forward(feat) for features stacked from feat_blocks, which the first layer's weight gradient
  // reads instead of feat (nn::MLP).
  torch::Tensor forward_over_blocks(const torch::Tensor& feat, const std::vector<torch::Tensor>& feat_blocks);
  nn::DiscDist dist(const torch::Tensor& feat);
  nn::MLP mlp{nullptr};
  torch::Tensor bins;  // buffer (255,)
};
TORCH_MODULE(DiscHead);

// MLP -> 1 logit (outscale 1), Bernoulli. Continue head.
class BernoulliHeadImpl : public torch::nn::Module {
 public:
  explicit BernoulliHeadImpl(const HeadOptions& options = {}, double outscale = 1.0);
  torch::Tensor forward(const torch::Tensor& feat);  // logits (..., 1)
  nn::BernoulliDist dist(const torch::Tensor& feat);
  nn::MLP mlp{nullptr};
};
TORCH_MODULE(BernoulliHead);

using RewardHead = DiscHead;
using ContHead = BernoulliHead;
using CriticHead = DiscHead;

}  // namespace hrssm::world
