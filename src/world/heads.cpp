#include "world/heads.h"

namespace hrssm::world {

void visit(fields::Visitor& v, HeadOptions& o) {
  v.block("heads");
  HRSSM_FIELD(v, o, units);
  HRSSM_FIELD(v, o, layers);
}

HeadOptions::HeadOptions() { fields::load_defaults(*this); }

DiscHeadImpl::DiscHeadImpl(const HeadOptions& options, double outscale) {
  mlp = register_module("mlp", nn::MLP(options.in, options.layers, options.units, nn::kDiscBins, outscale));
  bins = register_buffer("bins", nn::disc_bins());
}

torch::Tensor DiscHeadImpl::forward(const torch::Tensor& feat) { return mlp(feat); }

torch::Tensor DiscHeadImpl::forward_over_blocks(const torch::Tensor& feat, const std::vector<torch::Tensor>& feat_blocks) {
  return mlp->forward_over_blocks(feat, feat_blocks);
}

nn::DiscDist DiscHeadImpl::dist(const torch::Tensor& feat) { return nn::DiscDist(forward(feat), bins); }

BernoulliHeadImpl::BernoulliHeadImpl(const HeadOptions& options, double outscale) {
  mlp = register_module("mlp", nn::MLP(options.in, options.layers, options.units, 1, outscale));
}

torch::Tensor BernoulliHeadImpl::forward(const torch::Tensor& feat) { return mlp(feat); }

nn::BernoulliDist BernoulliHeadImpl::dist(const torch::Tensor& feat) {
  return nn::BernoulliDist(forward(feat));
}

}  // namespace hrssm::world
