#include "world/heads.h"

namespace hrssm::world {

DiscHeadImpl::DiscHeadImpl(const HeadOptions& options, double outscale) {
  mlp = register_module("mlp", nn::MLP(options.in, options.layers, options.units, nn::kDiscBins, outscale));
  bins = register_buffer("bins", nn::disc_bins());
}

torch::Tensor DiscHeadImpl::forward(const torch::Tensor& feat) { return mlp(feat); }

nn::DiscDist DiscHeadImpl::dist(const torch::Tensor& feat) { return nn::DiscDist(forward(feat), bins); }

BernoulliHeadImpl::BernoulliHeadImpl(const HeadOptions& options, double outscale) {
  mlp = register_module("mlp", nn::MLP(options.in, options.layers, options.units, 1, outscale));
}

torch::Tensor BernoulliHeadImpl::forward(const torch::Tensor& feat) { return mlp(feat); }

nn::BernoulliDist BernoulliHeadImpl::dist(const torch::Tensor& feat) {
  return nn::BernoulliDist(forward(feat));
}

}  // namespace hrssm::world
