// The DreamerV3 agent (docs/spec.md §7, 8): a world model (DreamerV3 or an HRSSM variant, see
// world/variant.h) plus the actor-critic, with the three entry points of the
// reference: policy (acting), train (one gradient step of both), report (a summary).
#pragma once

#include <torch/torch.h>

#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "agent/actor_critic.h"
#include "common/config.h"
#include "world/types.h"
#include "world/world_model.h"

namespace hrssm::agent {

// What the agent carries between acting steps of N envs. Default-constructed = no history
// (the first policy call starts from the learned initial state).
struct PolicyState {
  world::State latent;   // (N, ...) posterior, detached
  torch::Tensor action;  // (N, A) previous action, detached
  bool empty() const { return !latent.deter.defined(); }
};

class Agent {
 public:
  Agent(std::string name, std::unique_ptr<world::WorldModel> model, const ActorCriticOptions& behavior,
        bool collect_dyn_sample = true);

  // One acting step for N envs. image: uint8 (N, H, W, 3) on any device; is_first: bool or
  // uint8 (N). Uses the ONLINE encoder and posterior on unmasked frames, under InferenceMode.
  // training: sample from the actor; else its mode. Returns the raw actions (N, A) on device()
  // (not clipped: the env clips) and updates `state`.
  torch::Tensor policy(const torch::Tensor& image, const torch::Tensor& is_first, PolicyState& state,
                       bool training);

  // policy() in two halves, for callers that need the posterior with gradient (saliency maps
  // differentiate it with respect to the encoder's feature map), so outside InferenceMode.
  // observe: starts an empty `state` and returns the online posterior of `embed` (N, E) given
  // state's history; what policy() computes from model.embed(image). act: the action from that
  // posterior (pass it detached or inference-mode), with the noise of policy(); moves `state` on.
  world::State observe(const torch::Tensor& embed, const torch::Tensor& is_first, PolicyState& state);
  torch::Tensor act(const world::State& post, PolicyState& state, bool training);

  // Gaussian noise (std) added to the actions policy() returns, then clipped to [-1, 1], as
  // the reference's expl_amount (training) and eval_noise (evaluation); 0 = none.
  void set_action_noise(double training, double evaluation) {
    train_noise_ = training;
    eval_noise_ = evaluation;
  }

  // One gradient step: world-model step, then actor-critic step from its start states.
  // Updates whose loss or gradient is NaN or Inf are skipped (see nonfinite()); when the world
  // model's is, the actor-critic step is skipped too (its start states came from that pass).
  world::Metrics train(const world::Batch& batch);
  // What the last train() skipped: "model:<term>" for each non-finite world-model loss term
  // ("model:gradient" when only its gradient was), "actor", "critic". Empty = all applied.
  const std::vector<std::string>& nonfinite() const { return nonfinite_; }

  // Trainable parameter counts per module and in total (plus the untrained slow critic).
  nlohmann::json report() const;

  // What a checkpoint must hold, by name: the world model and the actor-critic modules (every
  // parameter and buffer, EMA targets, slow critic and return normaliser included) and every
  // optimiser. behavior_updates() is the one counter the agent owns.
  std::vector<std::pair<std::string, torch::nn::Module*>> checkpoint_modules();
  std::vector<std::pair<std::string, torch::optim::Optimizer*>> checkpoint_optimizers();
  // The enabled loss scales (precision 16 only; else none), named as their optimisers.
  std::vector<std::pair<std::string, nn::GradScaler*>> grad_scalers();
  int64_t behavior_updates() const { return behavior_->updates(); }
  void set_behavior_updates(int64_t n) { behavior_->set_updates(n); }

  // Data-parallel training (dist/group.h): gradients of the world model, actor and critic are
  // averaged over the ranks of `group` before each optimiser step, and the return normaliser
  // reads every rank's returns. nullptr = single process (nothing changes).
  void set_gradient_sync(dist::Group* group, int64_t bucket_bytes);
  // Every parameter and buffer of the world model and the actor-critic (EMA targets, slow
  // critic and return normaliser included) = rank 0's, so all ranks start alike.
  void broadcast_parameters(dist::Group& group);

  const std::string& name() const { return name_; }
  world::WorldModel& world_model() { return *model_; }
  ActorCritic& behavior() { return behavior_; }
  torch::Device device() const { return model_->device(); }
  int64_t action_dim() { return model_->action_dim(); }

 private:
  std::string name_;
  std::unique_ptr<world::WorldModel> model_;
  ActorCritic behavior_{nullptr};
  bool collect_dyn_sample_;
  double train_noise_ = 0.0, eval_noise_ = 0.0;
  std::vector<std::string> nonfinite_;
};

// Agent names accepted by make_agent (for --help and error messages).
std::vector<std::string> agent_names();

// Builds the agent the config names (key `agent`, or `agent_name` when not empty; one of
// agent_names(), else a UsageError). Seeds torch's generator from the config seed first,
// so the initial weights are a function of the seed.
std::unique_ptr<Agent> make_agent(const Config& config, int64_t action_dim, const torch::Device& device,
                                  const std::string& agent_name = "");

}  // namespace hrssm::agent
