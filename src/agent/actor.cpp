#include "agent/actor.h"

#include "common/error.h"

namespace hrssm::agent {

void visit(fields::Visitor& v, ActorOptions& o) {
  v.block("actor");
  HRSSM_FIELD(v, o, layers);
  HRSSM_FIELD(v, o, units);
  HRSSM_FIELD(v, o, min_std);
  HRSSM_FIELD(v, o, max_std);
  HRSSM_FIELD(v, o, entropy);
  HRSSM_FIELD(v, o, lr);
  HRSSM_FIELD(v, o, eps);
  HRSSM_FIELD(v, o, grad_clip);
}

ActorOptions::ActorOptions() { fields::load_defaults(*this); }

ActorImpl::ActorImpl(const ActorOptions& options) : options_(options) {
  if (options.action_dim <= 0) throw UsageError("actor: action_dim must be positive");
  // outscale 1.0: the reference passes the actor's output layer to uniform_weight_init(1.0).
  mlp = register_module(
      "mlp", nn::MLP(options.feat_dim, options.layers, options.units, 2 * options.action_dim, 1.0));
}

torch::Tensor ActorImpl::forward(const torch::Tensor& feat) { return mlp->forward(feat); }

nn::ActorNormal ActorImpl::dist(const torch::Tensor& feat) {
  return nn::ActorNormal(forward(feat), options_.min_std, options_.max_std);
}

}  // namespace hrssm::agent
