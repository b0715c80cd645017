#include "agent/options.h"

#include "common/error.h"
#include "world/hrssm_config.h"

namespace hrssm::agent {
namespace {

void require_value(const Config& c, const std::string& key, const std::string& expected) {
  const std::string v = c.get<std::string>(key);
  if (v != expected)
    throw UsageError("config " + key + "=" + v + " is not supported (only " + expected + ")");
}

}  // namespace

int64_t image_size(const Config& config) {
  const auto size = config.get<std::vector<int64_t>>("size");
  if (size.size() != 2 || size[0] != size[1])
    throw UsageError("config size must be a square [n, n] image size");
  return size[0];
}

void check_supported(const Config& c) {
  require_value(c, "actor_dist", "normal");
  require_value(c, "imag_gradient", "dynamics");
  require_value(c, "dyn_cell", "gru_layer_norm");
  require_value(c, "initial", "learned");
  require_value(c, "reward_head", "symlog_disc");
  require_value(c, "value_head", "symlog_disc");
  require_value(c, "opt", "adam");
  if (c.get<int>("kernel_size") != 4) throw UsageError("config kernel_size must be 4");
  if (c.get<int>("dyn_input_layers") != 1 || c.get<int>("dyn_output_layers") != 1 ||
      c.get<int>("dyn_rec_depth") != 1)
    throw UsageError("config dyn_input_layers/dyn_output_layers/dyn_rec_depth must be 1");
  if (c.get<int>("slow_target_update") < 1) throw UsageError("config slow_target_update must be >= 1");
  if (c.get<int>("imag_horizon") < 2) throw UsageError("config imag_horizon must be >= 2");
}

world::WorldModelOptions world_model_options(const Config& c, const std::string& agent, int64_t action_dim,
                                             const torch::Device& device) {
  world::WorldModelOptions o = world::WorldModelOptions::paper(action_dim, agent);
  o.encoder.image_size = image_size(c);
  o.encoder.depth = c.get<int64_t>("cnn_depth");
  o.encoder.minres = c.get<int64_t>("minres");
  o.decoder.depth = o.encoder.depth;
  o.rssm.stoch = c.get<int64_t>("dyn_stoch");
  o.rssm.discrete = c.get<int64_t>("dyn_discrete");
  o.rssm.deter = c.get<int64_t>("dyn_deter");
  o.rssm.hidden = c.get<int64_t>("dyn_hidden");
  o.rssm.unimix = c.get<double>("unimix_ratio");
  o.heads.units = c.get<int64_t>("units");
  o.heads.layers = c.get<int64_t>("reward_layers");
  if (c.get<int64_t>("cont_layers") != o.heads.layers)
    throw UsageError("config cont_layers must equal reward_layers (the heads share one size)");
  o.lr = c.get<double>("model_lr");
  o.eps = c.get<double>("opt_eps");
  o.grad_clip = c.get<double>("grad_clip");
  o.weight_decay = c.get<double>("weight_decay");
  o.precision = c.get<int>("precision");
  o.grad_heads = c.get<std::vector<std::string>>("grad_heads");
  o.kl_free = c.get<double>("kl_free");
  o.dyn_scale = c.get<double>("dyn_scale");
  o.rep_scale = c.get<double>("rep_scale");
  o.reward_scale = c.get<double>("reward_scale");
  o.cont_scale = c.get<double>("cont_scale");
  o.device = device;
  world::read_hrssm_options(c, o);
  return o;
}

ActorCriticOptions actor_critic_options(const Config& c, int64_t feat_dim, int64_t action_dim,
                                        const torch::Device& device) {
  ActorCriticOptions o;
  o.actor.feat_dim = feat_dim;
  o.actor.action_dim = action_dim;
  o.actor.layers = c.get<int64_t>("actor_layers");
  o.actor.units = c.get<int64_t>("units");
  o.actor.min_std = c.get<double>("actor_min_std");
  o.actor.max_std = c.get<double>("actor_max_std");
  o.critic.in = feat_dim;
  o.critic.layers = c.get<int64_t>("value_layers");
  o.critic.units = c.get<int64_t>("units");
  o.horizon = c.get<int64_t>("imag_horizon");
  o.discount = c.get<double>("discount");
  o.lambda = c.get<double>("discount_lambda");
  o.actor_entropy = c.get<double>("actor_entropy");
  o.imag_sample = c.get<bool>("imag_sample");
  o.reward_ema = c.get<bool>("reward_EMA");
  o.slow_value_target = c.get<bool>("slow_value_target");
  o.slow_target_update = c.get<int64_t>("slow_target_update");
  o.slow_target_fraction = c.get<double>("slow_target_fraction");
  o.actor_lr = c.get<double>("actor_lr");
  o.value_lr = c.get<double>("value_lr");
  o.eps = c.get<double>("ac_opt_eps");
  o.actor_grad_clip = c.get<double>("actor_grad_clip");
  o.value_grad_clip = c.get<double>("value_grad_clip");
  o.device = device;
  return o;
}

}  // namespace hrssm::agent
