#include "train/probe.h"

#include <cmath>
#include <vector>

#include "common/error.h"
#include "train/pool_views.h"

namespace hrssm::train {
namespace {

// The episode as the agent saw it: posteriors (T, ...), actions taken (T, A), rewards (T).
struct Episode {
  world::State posts;
  torch::Tensor actions;
  torch::Tensor rewards;
};

Episode play(agent::Agent& agent, env::EnvPool& envs, const std::string& behaviour) {
  c10::InferenceMode inference;
  const torch::Device device = agent.device();
  envs.reset(0);
  agent::PolicyState state;
  std::vector<world::State> posts;
  std::vector<torch::Tensor> actions;
  std::vector<float> rewards;
  for (;;) {
    torch::Tensor action = agent.policy(image_view(envs), first_view(envs), state, behaviour == "sample");
    if (behaviour == "zero") {
      action = torch::zeros_like(action);
      state.action = action;  // the model must see the action the env got
    }
    posts.push_back(state.latent);
    actions.push_back(action);
    const torch::Tensor host = action.to(torch::kCPU, torch::kFloat32).contiguous();
    envs.step(host.data_ptr<float>());
    rewards.push_back(envs.rewards()[0]);
    if (envs.is_last()[0]) break;
  }
  Episode e;
  e.posts = world::State::stack(posts, 0).flatten_batch(1);  // (T, ...)
  e.actions = torch::cat(actions, 0);                          // (T, A)
  e.rewards = torch::tensor(rewards, torch::TensorOptions().device(device));
  return e;
}

// Mean predicted reward per step over `horizon` imagined steps from every start in `start`,
// with actions from `rule` (k = step index, feat = the imagined state's features).
template <typename Rule>
torch::Tensor imagined_reward(world::WorldModel& model, const world::State& start, int horizon, Rule rule) {
  world::RSSM dynamics = model.rssm;
  world::State s = start;
  torch::Tensor f = world::feat(s);
  torch::Tensor total = torch::zeros({start.deter.size(0)}, start.deter.options());
  for (int k = 0; k < horizon; ++k) {
    s = dynamics->img_step(s, rule(k, f), /*sample=*/false);
    f = world::feat(s);  // the next rule's input and this step's reward-head input
    total = total + model.predict_reward(f);
  }
  return total / horizon;
}

double correlation(const torch::Tensor& a, const torch::Tensor& b) {
  const torch::Tensor x = a - a.mean(), y = b - b.mean();
  const double denom = std::sqrt((x * x).sum().item<double>() * (y * y).sum().item<double>());
  return denom > 0 ? (x * y).sum().item<double>() / denom : 0.0;
}

}  // namespace

nlohmann::json ProbeResult::to_json() const {
  return {{"steps", steps},
          {"real_return", real_return},
          {"mean_abs_action", mean_abs_action},
          {"windows", windows},
          {"real_reward_per_step", real_reward},
          {"open_loop_abs_error", open_loop_error},
          {"open_loop_corr", open_loop_corr},
          {"imagined_reward_per_step", imagined},
          {"value_mean", value_mean}};
}

ProbeResult probe_world_model(agent::Agent& agent, env::EnvPool& envs, const ProbeOptions& options) {
  if (options.behaviour != "mode" && options.behaviour != "sample" && options.behaviour != "zero")
    throw UsageError("probe: behaviour must be mode, sample or zero, got '" + options.behaviour + "'");
  if (options.horizon < 1) throw UsageError("probe: horizon must be >= 1");
  if (envs.size() != 1) throw UsageError("probe: needs a pool of exactly one env");
  const Episode ep = play(agent, envs, options.behaviour);
  const int steps = static_cast<int>(ep.rewards.size(0));
  const int h = options.horizon;
  if (steps < h) throw UsageError("probe: the episode (" + std::to_string(steps) + " steps) is shorter than the horizon");

  c10::InferenceMode inference;
  world::WorldModel& model = agent.world_model();
  auto& actor = agent.behavior()->actor;
  // Window i starts at the posterior of step i; its action k is the one taken at step i + k,
  // and its real rewards are those of steps i .. i + h - 1 (reward t arrives with o_{t+1}).
  const int windows = steps - h + 1;
  const world::State start = ep.posts.index_rows(torch::arange(windows, torch::TensorOptions().device(agent.device())));
  const torch::Tensor real = ep.rewards.unfold(0, h, 1).mean(-1);  // (windows)

  ProbeResult r;
  r.steps = steps;
  r.real_return = ep.rewards.sum().item<double>();
  r.mean_abs_action = ep.actions.abs().mean().item<double>();
  r.windows = windows;
  r.real_reward = real.mean().item<double>();
  const torch::Tensor open_loop = imagined_reward(model, start, h, [&](int k, const torch::Tensor&) {
    return ep.actions.slice(0, k, k + windows);
  });
  r.open_loop_error = (open_loop - real).abs().mean().item<double>();
  r.open_loop_corr = correlation(open_loop, real);
  r.imagined["open_loop"] = open_loop.mean().item<double>();
  r.imagined["actor"] =
      imagined_reward(model, start, h, [&](int, const torch::Tensor& f) { return actor->dist(f).mode(); })
          .mean()
          .item<double>();
  const torch::Tensor like = ep.actions.slice(0, 0, windows);
  for (const auto& [name, value] : std::vector<std::pair<std::string, double>>{{"zero", 0.0}, {"plus", 1.0}, {"minus", -1.0}})
    r.imagined[name] =
        imagined_reward(model, start, h, [&](int, const torch::Tensor&) { return torch::full_like(like, value); })
            .mean()
            .item<double>();
  r.value_mean = agent.behavior()->critic->dist(world::feat(ep.posts)).mode().mean().item<double>();
  return r;
}

}  // namespace hrssm::train
