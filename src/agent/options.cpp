#include "agent/options.h"

#include "common/error.h"

namespace hrssm::agent {

ActorCriticOptions actor_critic_options(const Config& c, int64_t feat_dim, int64_t action_dim,
                                        const torch::Device& device) {
  ActorCriticOptions o;
  const ConfigBlock actor(c, "actor");
  o.actor.feat_dim = feat_dim;
  o.actor.action_dim = action_dim;
  o.actor.layers = actor.get<int64_t>("layers");
  o.actor.units = actor.get<int64_t>("units");
  o.actor.min_std = actor.get<double>("min_std");
  o.actor.max_std = actor.get<double>("max_std");
  o.actor_entropy = actor.get<double>("entropy");
  o.actor_lr = actor.get<double>("lr");
  o.actor_eps = actor.get<double>("eps");
  o.actor_grad_clip = actor.get<double>("grad_clip");
  actor.expect_all_read();

  const ConfigBlock critic(c, "critic");
  o.critic.in = feat_dim;
  o.critic.layers = critic.get<int64_t>("layers");
  o.critic.units = critic.get<int64_t>("units");
  o.value_lr = critic.get<double>("lr");
  o.value_eps = critic.get<double>("eps");
  o.value_grad_clip = critic.get<double>("grad_clip");
  o.slow_value_target = critic.get<bool>("slow_target");
  o.slow_target_update = critic.get<int64_t>("slow_target_update");
  o.slow_target_fraction = critic.get<double>("slow_target_fraction");
  critic.expect_all_read();
  if (o.slow_target_update < 1) throw UsageError("config critic.slow_target_update must be >= 1");

  const BehaviorSettings behavior = behavior_settings(c);
  o.horizon = behavior.horizon;
  o.discount = behavior.discount;
  o.lambda = behavior.lambda;
  o.imag_sample = behavior.imag_sample;
  o.reward_ema = behavior.return_normalization;
  o.device = device;
  return o;
}

BehaviorSettings behavior_settings(const Config& c) {
  const ConfigBlock block(c, "behavior");
  BehaviorSettings b;
  b.discount = block.get<double>("discount");
  b.lambda = block.get<double>("lambda");
  b.horizon = block.get<int64_t>("horizon");
  b.imag_sample = block.get<bool>("imag_sample");
  b.return_normalization = block.get<bool>("return_normalization");
  b.collect_dyn_sample = block.get<bool>("collect_dyn_sample");
  b.expl_amount = block.get<double>("expl_amount");
  b.eval_noise = block.get<double>("eval_noise");
  block.expect_all_read();
  if (b.horizon < 2) throw UsageError("config behavior.horizon must be >= 2");
  if (b.expl_amount < 0 || b.eval_noise < 0) throw UsageError("config behavior.expl_amount and eval_noise must be >= 0");
  return b;
}

}  // namespace hrssm::agent
