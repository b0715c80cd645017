#include "agent/options.h"

#include "common/error.h"
#include "common/fields.h"

namespace hrssm::agent {
namespace {

void validate(const BehaviorSettings& b) {
  if (b.horizon < 2) throw UsageError("config behavior.horizon must be >= 2");
  if (b.expl_amount < 0 || b.eval_noise < 0) throw UsageError("config behavior.expl_amount and eval_noise must be >= 0");
}

}  // namespace

ActorCriticOptions actor_critic_options(const Config& c, int64_t feat_dim, int64_t action_dim,
                                        const torch::Device& device) {
  ActorCriticOptions o = fields::read<ActorCriticOptions>(c);
  if (o.critic.slow_target_update < 1) throw UsageError("config critic.slow_target_update must be >= 1");
  validate(o.behavior);
  o.actor.feat_dim = feat_dim;
  o.actor.action_dim = action_dim;
  o.critic.in = feat_dim;
  o.device = device;
  return o;
}

BehaviorSettings behavior_settings(const Config& c) {
  const BehaviorSettings b = fields::read<BehaviorSettings>(c);
  validate(b);
  return b;
}

}  // namespace hrssm::agent
