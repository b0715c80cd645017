// DreamerV3 actor-critic in imagination ("ImagBehavior", docs/spec.md §7): it imagines with the
// world model's ONLINE dynamics and heads.
#pragma once

#include <torch/torch.h>

#include <memory>

#include "agent/actor.h"
#include "agent/critic.h"
#include "common/fields.h"
#include "dist/grad_sync.h"
#include "nn/grad_scaler.h"
#include "agent/return_normalizer.h"
#include "world/types.h"
#include "world/world_model.h"

namespace hrssm::agent {

// The config's `critic` block (fields named as its keys) and the world model's feature size.
struct CriticOptions {
  int64_t in = 1536;
  int64_t layers{}, units{};
  double lr{}, eps{}, grad_clip{};  // Adam learning rate and epsilon, gradient norm clip
  bool slow_target{};               // regularise toward a slow EMA copy of the critic
  int64_t slow_target_update{};     // gradient steps between slow-critic updates
  double slow_target_fraction{};    // EMA rate of the slow critic
  CriticOptions();  // configs/configs.yaml's values
  world::HeadOptions head() const;  // the network: in, layers, units
};
void visit(fields::Visitor& v, CriticOptions& o);

// The config's `behavior` block: imagination (horizon, discount, lambda, sampling, return
// normalisation) and acting (posterior sampling, action noise).
struct BehaviorSettings {
  double discount{}, lambda{};
  int64_t horizon{};                // imagined states including the start
  bool imag_sample{};               // sample the imagined latents (else their mode)
  bool return_normalization{};      // the reference's reward_EMA
  bool collect_dyn_sample{};        // sample the posterior while acting
  double expl_amount{}, eval_noise{};  // std of Gaussian noise on training / evaluation actions
  BehaviorSettings();  // configs/configs.yaml's values
};
void visit(fields::Visitor& v, BehaviorSettings& o);

// The actor, critic and behavior blocks; the actor's feat_dim and action_dim and the critic's
// `in` must match the world model.
struct ActorCriticOptions {
  ActorOptions actor;
  CriticOptions critic;
  BehaviorSettings behavior;
  torch::Device device = torch::kCPU;
  // Dynamic loss scales for the actor's and the critic's updates (nn/grad_scaler.h): on with
  // the world model's precision 16 (the Agent sets it), as each dreamerv3-torch optimiser has one.
  bool loss_scaling = false;
};
void visit(fields::Visitor& v, ActorCriticOptions& o);

// Imagined trajectory, time-major (H, N, ...). Nothing of it is stacked while the actor's
// backward runs (the step's memory peak): the features stay the per-step tensors that the actor's
// first layer keeps anyway, and feats() stacks a copy for whoever needs one (the heads' forward,
// whose frozen layers keep no input and whose critic keeps the per-step tensors instead; the
// dump). At paper size each stacked copy of 15 x 1024 features is 90 MiB, of stoch, deter and
// logits ~150 MiB.
struct Imagination {
  std::vector<torch::Tensor> feat_steps;  // H x (N, F): cat(flatten(stoch), deter) of s_0..s_{H-1}
  torch::Tensor actions; // (H, N, A): a_k sampled at s_k (rescaled to [-1, 1] as the RSSM saw it)
  torch::Tensor entropy; // (H, N): policy entropy at the detached features
  torch::Tensor logits;  // (H, N, S, K): only when imagine() is asked to keep them; else undefined
  int64_t stoch = 0, classes = 0;  // S, K

  // (H, N, F): feat_steps stacked (a copy, differentiable).
  torch::Tensor feats() const;
  // s_0..s_{H-1}: stoch and deter are views of a stacked copy; logit is `logits` (undefined
  // unless kept).
  world::State states() const;
};

// What the returns are computed from, for imagined features (H, N, F): (H, N) each.
struct ImaginedTargets {
  torch::Tensor reward;  // the reward head's mode
  torch::Tensor cont;    // discount * P(continue)
  torch::Tensor value;   // the critic's mode
  torch::Tensor value_logits;  // (H, N, bins): the critic's logits, whose mode `value` is
};

class ActorCriticImpl : public torch::nn::Module {
 public:
  explicit ActorCriticImpl(const ActorCriticOptions& options);

  // One actor-critic update from the world model's start states (B, T, ...), in the order of
  // docs/spec.md §7: slow critic EMA, imagination, λ-returns, normalisation, actor step, critic step.
  // An update whose loss or gradient is NaN or Inf is skipped (that network and its optimiser
  // untouched) and named in nonfinite() ("actor", "critic") until the next train().
  world::Metrics train(world::WorldModel& model, const world::State& start);
  const std::vector<std::string>& nonfinite() const { return nonfinite_; }

  // Rolls the policy out for `horizon` states from `start` (N, ...) with the online dynamics.
  // keep_logits: also stack the states' logits (`hrssm debug dump-step`; training does not).
  Imagination imagine(world::WorldModel& model, const world::State& start, bool keep_logits = false);

  // Reward, discounted continue and value of imagined features (with gradient to the features).
  // feat_steps: the per-step tensors that `feats` stacks (Imagination::feat_steps), which the
  // critic's first layer then keeps for its weight's gradient instead of the stack.
  ImaginedTargets targets(world::WorldModel& model, const torch::Tensor& feats,
                          const std::vector<torch::Tensor>& feat_steps = {});

  // The trainable parameters (actor + critic; not the slow critic).
  std::vector<torch::Tensor> trainable_parameters();
  torch::optim::Adam& actor_optimizer() { return *actor_opt_; }
  torch::optim::Adam& value_optimizer() { return *value_opt_; }
  nn::GradScaler& actor_scaler() { return actor_scaler_; }
  nn::GradScaler& value_scaler() { return value_scaler_; }
  // Number of train() calls so far (drives the slow-critic schedule); saved in checkpoints.
  int64_t updates() const { return updates_; }
  void set_updates(int64_t updates) { updates_ = updates; }
  const ActorCriticOptions& options() const { return options_; }
  // Data-parallel training: the actor's and the critic's gradients are averaged over the ranks
  // of `group` before clipping, and the return normaliser gathers every rank's returns.
  // nullptr (world size 1) = none of it.
  void set_gradient_sync(dist::Group* group, int64_t bucket_bytes);

  Actor actor{nullptr};
  Critic critic{nullptr};
  Critic slow_critic{nullptr};  // not trained: follows `critic` by soft_update
  ReturnNormalizer return_normalizer{nullptr};

 private:
  void update_slow_critic();
  ActorCriticOptions options_;
  std::unique_ptr<torch::optim::Adam> actor_opt_, value_opt_;
  std::unique_ptr<dist::GradAverager> actor_sync_, value_sync_;
  nn::GradScaler actor_scaler_, value_scaler_;
  int64_t updates_ = 0;
  std::vector<std::string> nonfinite_;
};
TORCH_MODULE(ActorCritic);

}  // namespace hrssm::agent
