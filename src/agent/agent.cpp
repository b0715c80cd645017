#include "agent/agent.h"

#include "agent/options.h"
#include "common/error.h"
#include "common/rng.h"
#include "world/param_count.h"
#include "world/world_config.h"

namespace hrssm::agent {

std::vector<std::string> agent_names() { return world::world_model_agent_names(); }

Agent::Agent(std::string name, std::unique_ptr<world::WorldModel> model, const ActorCriticOptions& behavior,
             bool collect_dyn_sample)
    : name_(std::move(name)), model_(std::move(model)), collect_dyn_sample_(collect_dyn_sample) {
  ActorCriticOptions options = behavior;
  options.loss_scaling = model_->grad_scaler().enabled();
  behavior_ = ActorCritic(options);
}

torch::Tensor Agent::policy(const torch::Tensor& image, const torch::Tensor& is_first, PolicyState& state,
                            bool training) {
  c10::InferenceMode inference;
  const torch::Tensor embed = model_->embed(image);
  return act(observe(embed, is_first, state), state, training);
}

world::State Agent::observe(const torch::Tensor& embed, const torch::Tensor& is_first, PolicyState& state) {
  const int64_t n = embed.size(0);
  if (state.empty()) {
    state.latent = model_->initial(n);
    state.action = torch::zeros({n, action_dim()}, torch::TensorOptions().device(device()));
  }
  const torch::Tensor first = is_first.to(device(), torch::kBool);
  return model_->obs_step(state.latent, state.action, embed, first, collect_dyn_sample_).first;
}

torch::Tensor Agent::act(const world::State& post, PolicyState& state, bool training) {
  const nn::ActorNormal pi = behavior_->actor->dist(world::feat(post));
  torch::Tensor action = training ? pi.sample() : pi.mode();
  const double noise = training ? train_noise_ : eval_noise_;
  if (noise > 0) action = (action + noise * torch::randn_like(action)).clamp(-1.0, 1.0);
  state.latent = post;
  state.action = action;
  return action;
}

world::Metrics Agent::train(const world::Batch& batch) {
  world::TrainResult wm = model_->train_step(batch);
  nonfinite_.clear();
  for (const auto& term : wm.nonfinite) nonfinite_.push_back("model:" + term);
  if (!nonfinite_.empty()) return std::move(wm.metrics);
  world::Metrics metrics = behavior_->train(*model_, wm.start);
  nonfinite_.insert(nonfinite_.end(), behavior_->nonfinite().begin(), behavior_->nonfinite().end());
  for (auto& [k, v] : wm.metrics) metrics[k] = v;
  return metrics;
}

nlohmann::json Agent::report() const {
  nlohmann::json j;
  int64_t wm_total = 0;
  nlohmann::json wm = nlohmann::json::object();
  for (const auto& [k, v] : model_->named_parameter_counts()) {
    wm[k] = v;
    wm_total += v;
  }
  const int64_t actor = world::count_parameters(*behavior_->actor);
  const int64_t critic = world::count_parameters(*behavior_->critic);
  int64_t slow = 0;
  for (const auto& p : behavior_->slow_critic->parameters()) slow += p.numel();
  j["agent"] = name_;
  j["world_model"] = wm;
  j["world_model_total"] = wm_total;
  j["actor"] = actor;
  j["critic"] = critic;
  j["trainable_total"] = wm_total + actor + critic;
  j["slow_critic"] = slow;  // not trained (EMA of the critic)
  int64_t all = 0;
  for (const auto& p : model_->parameters()) all += p.numel();
  for (const auto& p : behavior_->parameters()) all += p.numel();
  j["all_parameters"] = all;  // every nn parameter: trainable + EMA targets + slow critic
  // HRSSM's EMA encoder/RSSM copies (docs/spec.md §10: 17.51 M with targets for A = 6); 0 otherwise.
  j["ema_targets"] = all - slow - (wm_total + actor + critic);
  j["trainable_plus_ema_targets"] = all - slow;
  return j;
}

void Agent::set_gradient_sync(dist::Group* group, int64_t bucket_bytes) {
  model_->set_gradient_sync(group, bucket_bytes);
  behavior_->set_gradient_sync(group, bucket_bytes);
}

void Agent::broadcast_parameters(dist::Group& group) {
  std::vector<torch::Tensor> tensors;
  for (torch::nn::Module* m : {static_cast<torch::nn::Module*>(model_.get()), static_cast<torch::nn::Module*>(behavior_.get())}) {
    for (const auto& p : m->parameters()) tensors.push_back(p);
    for (const auto& b : m->buffers()) tensors.push_back(b);
  }
  group.broadcast(tensors);
}

std::vector<std::pair<std::string, torch::nn::Module*>> Agent::checkpoint_modules() {
  return {{"world_model", model_.get()}, {"behavior", behavior_.get()}};
}

std::vector<std::pair<std::string, torch::optim::Optimizer*>> Agent::checkpoint_optimizers() {
  std::vector<std::pair<std::string, torch::optim::Optimizer*>> out;
  out.emplace_back("world_model_0", &model_->optimizer());  // the name checkpoints have always used
  out.emplace_back("actor", &behavior_->actor_optimizer());
  out.emplace_back("value", &behavior_->value_optimizer());
  return out;
}

std::vector<std::pair<std::string, nn::GradScaler*>> Agent::grad_scalers() {
  std::vector<std::pair<std::string, nn::GradScaler*>> out;
  for (auto& named : std::vector<std::pair<std::string, nn::GradScaler*>>{
           {"world_model", &model_->grad_scaler()}, {"actor", &behavior_->actor_scaler()},
           {"value", &behavior_->value_scaler()}})
    if (named.second->enabled()) out.push_back(named);
  return out;
}

std::unique_ptr<Agent> make_agent(const Config& config, int64_t action_dim, const torch::Device& device,
                                  const std::string& agent_name) {
  const std::string name = agent_name.empty() ? config.get<std::string>("agent") : agent_name;
  // All network initialisers draw from torch's generator: seed it from the run seed.
  torch::manual_seed(Rng(static_cast<uint64_t>(config.get<int64_t>("seed"))).fork("torch").next_u64());
  auto model = std::make_unique<world::WorldModel>(world::world_model_options(config, name, action_dim, device));
  const ActorCriticOptions ac = actor_critic_options(config, model->feat_dim(), action_dim, device);
  const BehaviorSettings behavior = behavior_settings(config);
  auto agent = std::make_unique<Agent>(name, std::move(model), ac, behavior.collect_dyn_sample);
  agent->set_action_noise(behavior.expl_amount, behavior.eval_noise);
  return agent;
}

}  // namespace hrssm::agent
