#include "agent/actor_critic.h"

#include <optional>

#include "agent/lambda_return.h"
#include "dist/checked_step.h"
#include "nn/autocast.h"
#include "nn/bf16_product.h"
#include "nn/dist.h"
#include "nn/grad.h"

namespace hrssm::agent {
namespace {

std::unique_ptr<torch::optim::Adam> make_adam(const std::vector<torch::Tensor>& params, double lr,
                                              double eps) {
  return std::make_unique<torch::optim::Adam>(params, torch::optim::AdamOptions(lr).eps(eps));
}

// zero_grad, then the gradient of `loss` into `params` only. Restricting backward to `params`
// keeps gradients of the (frozen but differentiable) world model and of the other network out of
// their .grad fields, as the reference's RequiresGrad guards do. `retain_graph`: keep the graph
// for a later backward through part of it. `sync` (data-parallel only): zeroes in place.
void backward_into(torch::optim::Adam& opt, const std::vector<torch::Tensor>& params, const torch::Tensor& loss,
                   bool retain_graph, dist::GradAverager* sync) {
  dist::zero_grad(opt, sync);
  loss.backward({}, retain_graph, /*create_graph=*/false, c10::optional<at::TensorList>(params));
}

// Unscales, clips and steps the gradient of scaler.scale(loss) that backward_into left in
// `params` (dist/checked_step.h); returns the pre-clip norm. A NaN or Inf loss or gradient skips
// the step and appends `name` to `nonfinite`; a float16 overflow skips it only.
torch::Tensor clip_and_step(torch::optim::Adam& opt, const std::vector<torch::Tensor>& params,
                            const torch::Tensor& loss, double clip, const char* name, nn::GradScaler& scaler,
                            world::Metrics& metrics, std::vector<std::string>& nonfinite, dist::GradAverager* sync) {
  const dist::CheckedGradient checked = dist::check_gradient(loss, params, clip, scaler, sync, metrics, name);
  if (checked.verdict == nn::StepVerdict::kStep) {
    opt.step();
    return checked.norm;
  }
  dist::zero_grad(opt, sync);
  if (checked.verdict == nn::StepVerdict::kNonFinite) nonfinite.push_back(name);
  return checked.norm;
}

// Clears requires_grad on every parameter of `modules` that has it, for the guard's lifetime, and
// sets it again after. The reference's RequiresGrad guards leave a network's parameters without
// requires_grad outside its own update, so in the actor's update the world model and the critic
// are frozen but differentiable paths. Frozen, their layers keep no inputs for weight gradients
// that nobody computes (nn/matmul.cpp): the imagination's graph holds only what the actor's
// gradient needs.
class FrozenParameters {
 public:
  explicit FrozenParameters(std::initializer_list<const torch::nn::Module*> modules) {
    for (const auto* m : modules)
      for (auto& p : m->parameters())
        if (p.requires_grad()) params_.push_back(p);
    for (auto& p : params_) p.set_requires_grad(false);
  }
  ~FrozenParameters() {
    for (auto& p : params_) p.set_requires_grad(true);
  }
  FrozenParameters(const FrozenParameters&) = delete;
  FrozenParameters& operator=(const FrozenParameters&) = delete;

 private:
  std::vector<torch::Tensor> params_;
};

void add_stats(world::Metrics& m, const std::string& name, const torch::Tensor& x) {
  const torch::Tensor d = x.detach();
  m[name + "_mean"] = d.mean();
  m[name + "_std"] = d.std();
}

}  // namespace

void visit(fields::Visitor& v, CriticOptions& o) {
  v.block("critic");
  HRSSM_FIELD(v, o, layers);
  HRSSM_FIELD(v, o, units);
  HRSSM_FIELD(v, o, lr);
  HRSSM_FIELD(v, o, eps);
  HRSSM_FIELD(v, o, grad_clip);
  HRSSM_FIELD(v, o, slow_target);
  HRSSM_FIELD(v, o, slow_target_update);
  HRSSM_FIELD(v, o, slow_target_fraction);
}

CriticOptions::CriticOptions() { fields::load_defaults(*this); }

world::HeadOptions CriticOptions::head() const {
  world::HeadOptions h;
  h.in = in;
  h.layers = layers;
  h.units = units;
  return h;
}

void visit(fields::Visitor& v, BehaviorSettings& o) {
  v.block("behavior");
  HRSSM_FIELD(v, o, discount);
  HRSSM_FIELD(v, o, lambda);
  HRSSM_FIELD(v, o, horizon);
  HRSSM_FIELD(v, o, imag_sample);
  HRSSM_FIELD(v, o, return_normalization);
  HRSSM_FIELD(v, o, collect_dyn_sample);
  HRSSM_FIELD(v, o, expl_amount);
  HRSSM_FIELD(v, o, eval_noise);
}

BehaviorSettings::BehaviorSettings() { fields::load_defaults(*this); }

void visit(fields::Visitor& v, ActorCriticOptions& o) {
  visit(v, o.actor);
  visit(v, o.critic);
  visit(v, o.behavior);
}

ActorCriticImpl::ActorCriticImpl(const ActorCriticOptions& options)
    : options_(options), actor_scaler_(options.loss_scaling), value_scaler_(options.loss_scaling) {
  actor = register_module("actor", Actor(options.actor));
  critic = register_module("critic", Critic(options.critic.head(), /*outscale=*/0.0));
  slow_critic = register_module("slow_critic", Critic(options.critic.head(), /*outscale=*/0.0));
  return_normalizer = register_module("return_normalizer", ReturnNormalizer());
  hard_update(*slow_critic, *critic);
  for (auto& p : slow_critic->parameters()) p.set_requires_grad(false);
  to(options.device);
  actor_opt_ = make_adam(actor->parameters(), options.actor.lr, options.actor.eps);
  value_opt_ = make_adam(critic->parameters(), options.critic.lr, options.critic.eps);
}

std::vector<torch::Tensor> ActorCriticImpl::trainable_parameters() {
  auto params = actor->parameters();
  for (auto& p : critic->parameters()) params.push_back(p);
  return params;
}

void ActorCriticImpl::set_gradient_sync(dist::Group* group, int64_t bucket_bytes) {
  actor_sync_ = group ? std::make_unique<dist::GradAverager>(*group, actor->parameters(), bucket_bytes) : nullptr;
  value_sync_ = group ? std::make_unique<dist::GradAverager>(*group, critic->parameters(), bucket_bytes) : nullptr;
  return_normalizer->set_group(group);
}

void ActorCriticImpl::update_slow_critic() {
  if (options_.critic.slow_target && updates_ % options_.critic.slow_target_update == 0)
    soft_update(*slow_critic, *critic, options_.critic.slow_target_fraction);
  ++updates_;
}

torch::Tensor Imagination::feats() const { return torch::stack(feat_steps, 0); }

world::State Imagination::states() const {
  const int64_t flat = stoch * classes;
  const torch::Tensor f = feats();
  return {f.narrow(-1, 0, flat).unflatten(-1, {stoch, classes}), f.narrow(-1, flat, f.size(-1) - flat), logits};
}

Imagination ActorCriticImpl::imagine(world::WorldModel& model, const world::State& start, bool keep_logits) {
  world::RSSM dynamics = model.rssm;
  const int64_t horizon = options_.behavior.horizon;
  world::State state = start;
  std::vector<torch::Tensor> feats, actions, entropies, logits;
  for (int64_t k = 0; k < horizon; ++k) {
    const torch::Tensor f = world::feat(state);
    // behavior_stop_grad: the actor sees detached features; its gradient comes through the
    // sampled action and the dynamics.
    const nn::ActorNormal pi = actor->dist(f.detach());
    const torch::Tensor a = pi.rsample();
    feats.push_back(f);
    if (keep_logits) logits.push_back(state.logit);
    // The RSSM rescales actions to [-1, 1]; store what it saw, as the reference's in-place edit
    // does. The stored copy is read detached only (metrics), so the dynamics' gradient is that of
    // img_step(state, a).
    const torch::Tensor scaled = world::scale_action(a);
    actions.push_back(scaled);
    entropies.push_back(pi.entropy());
    if (k + 1 < horizon) state = dynamics->img_step_scaled(state, scaled, options_.behavior.imag_sample);
  }
  return {std::move(feats), torch::stack(actions, 0), torch::stack(entropies, 0),
          keep_logits ? torch::stack(logits, 0) : torch::Tensor(), start.stoch.size(-2), start.stoch.size(-1)};
}

ImaginedTargets ActorCriticImpl::targets(world::WorldModel& model, const torch::Tensor& feats,
                                         const std::vector<torch::Tensor>& feat_steps) {
  torch::Tensor reward = model.predict_reward(feats);
  torch::Tensor cont = options_.behavior.discount * model.predict_cont(feats);
  torch::Tensor value_logits = feat_steps.empty() ? critic->forward(feats) : critic->forward_over_blocks(feats, feat_steps);
  torch::Tensor value = nn::DiscDist(value_logits).mode();
  return {std::move(reward), std::move(cont), std::move(value), std::move(value_logits)};
}

world::Metrics ActorCriticImpl::train(world::WorldModel& model, const world::State& start) {
  const nn::CpuBf16Products bf16(nn::cpu_bf16_precision(model.precision(), model.device()));
  world::Metrics metrics;
  nonfinite_.clear();
  update_slow_critic();

  // The world model is frozen for both updates (FrozenParameters). The critic is not: one forward
  // of it serves both updates, as the reference's two forwards see the same parameters (its
  // actor's step, between them, changes only the actor). Its v_k enter the actor's returns, and
  // its logits at k < H-1 the critic's loss. Each backward is restricted to its own network's
  // parameters (backward_into), so the actor's loss leaves the critic's .grad alone, as the
  // reference's RequiresGrad guard on the critic does, and the critic's loss, on features it
  // reads without their history, never reaches the dynamics: the same gradients as the
  // reference's second forward on detached features. The cost is memory: the critic's layers keep
  // their inputs for its weights' gradients until the critic's backward (its first layer the
  // per-step features, which the actor keeps anyway; its two hidden layers' ~60 MiB at paper size).
  const FrozenParameters frozen_model({&model});
  // precision 16: the forward passes run under float16 autocast, the backward passes outside.
  std::optional<nn::Autocast> autocast(std::in_place, model.precision());
  const Imagination imag = imagine(model, start.flatten_batch(start.deter.dim() - 2));
  torch::Tensor feats = imag.feats();
  const auto [reward, cont, value, value_logits] = targets(model, feats, imag.feat_steps);
  const torch::Tensor returns = lambda_returns(reward, cont, value, options_.behavior.lambda);
  const torch::Tensor weights = imagination_weights(cont).slice(0, 0, -1);
  const torch::Tensor base = value.slice(0, 0, -1);

  ReturnScale norm{torch::zeros({}, returns.options()), torch::ones({}, returns.options())};
  if (options_.behavior.return_normalization) norm = return_normalizer->update(returns);
  const torch::Tensor advantage = (returns - norm.offset) / norm.scale - (base - norm.offset) / norm.scale;
  const torch::Tensor entropy = imag.entropy.slice(0, 0, -1);
  const torch::Tensor a_loss = actor_loss(advantage, entropy, weights, options_.actor.entropy);
  torch::Tensor slow_mean;
  {
    torch::NoGradGuard no_grad;
    slow_mean = slow_critic->dist(feats.slice(0, 0, -1).detach()).mode();
  }
  feats.reset();  // the stacked copy: no layer kept it (targets), so it goes before the backward
  const double slow_weight = options_.critic.slow_target ? 1.0 : 0.0;
  const torch::Tensor v_loss =
      critic_loss(value_logits.slice(0, 0, -1), returns.detach(), slow_mean, weights, slow_weight);
  autocast.reset();
  // The critic's backward first, keeping the graph: it runs through the critic's layers only, and
  // the actor's, which needs them too, then frees the whole graph as it goes (the step's memory
  // peak is the start of that backward). The critic steps after it, as the actor's backward
  // reads the critic's weights.
  backward_into(*value_opt_, critic->parameters(), value_scaler_.scale(v_loss), /*retain_graph=*/true,
                value_sync_.get());
  backward_into(*actor_opt_, actor->parameters(), actor_scaler_.scale(a_loss), /*retain_graph=*/false,
                actor_sync_.get());
  metrics["actor_grad_norm"] = clip_and_step(*actor_opt_, actor->parameters(), a_loss, options_.actor.grad_clip,
                                             "actor", actor_scaler_, metrics, nonfinite_, actor_sync_.get());
  metrics["value_grad_norm"] = clip_and_step(*value_opt_, critic->parameters(), v_loss, options_.critic.grad_clip,
                                             "critic", value_scaler_, metrics, nonfinite_, value_sync_.get());

  metrics["actor_loss"] = a_loss.detach();
  metrics["value_loss"] = v_loss.detach();
  metrics["actor_entropy"] = entropy.detach().mean();
  metrics["ema_005"] = return_normalizer->values()[0].clone();
  metrics["ema_095"] = return_normalizer->values()[1].clone();
  metrics["return_scale"] = norm.scale;
  add_stats(metrics, "value", value);
  add_stats(metrics, "target", returns);
  add_stats(metrics, "imag_reward", reward);
  add_stats(metrics, "imag_cont", cont);
  add_stats(metrics, "imag_action", imag.actions);
  return metrics;
}

}  // namespace hrssm::agent
