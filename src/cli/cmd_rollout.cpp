// `hrssm rollout`: one JSON object per agent step, for comparing dynamics and rewards with
// another MuJoCo implementation of the same task.
#include <fstream>

#include <nlohmann/json.hpp>

#include "cli/command.h"
#include "cli/env_options.h"
#include "common/error.h"
#include "common/rng.h"

namespace hrssm::cli {
namespace {

struct RolloutOptions {
  EnvOptions env;
  std::string policy = "random";
  int steps = 500;
  std::string out;
};

std::vector<double> vec(const double* p, int n) { return std::vector<double>(p, p + n); }

nlohmann::json row(const env::Env& e, int t, const std::vector<float>& action) {
  const auto& ts = e.last();
  const auto& p = e.physics();
  nlohmann::json j;
  j["t"] = t;
  j["action"] = action;
  j["reward"] = ts.reward;
  j["discount"] = ts.discount;
  j["is_first"] = ts.is_first;
  j["is_last"] = ts.is_last;
  j["qpos"] = vec(p.d->qpos, p.m->nq);
  j["qvel"] = vec(p.d->qvel, p.m->nv);
  j["obs"] = ts.obs;
  if (ts.success >= 0) j["success"] = ts.success == 1;
  if (ts.is_first) j.update(e.reset_info());
  return j;
}

int run(const RolloutOptions& o) {
  check_env_options(o.env);
  std::ofstream out(o.out);
  if (!out) throw UsageError("cannot write '" + o.out + "'");
  auto e = make_env(o.env, o.env.seed, /*render=*/false);
  Rng policy_rng = Rng(o.env.seed).fork("policy");
  std::vector<float> action(e->action_dim(), 0.f);
  if (o.policy == "scripted" && !e->controller().scripted_action(e->physics(), 0, action.data()))
    throw UsageError("task '" + e->task().name() + "' has no scripted policy (lift_cube and turn_faucet have one)");
  e->reset();
  nlohmann::json first = row(*e, 0, action);
  first["env"] = episode_settings(o.env).to_json();  // the episode settings and where each came from
  out << first.dump() << '\n';
  for (int t = 1; t <= o.steps; ++t) {
    if (o.policy == "scripted") {
      e->controller().scripted_action(e->physics(), e->last().agent_step * e->config().action_repeat, action.data());
    } else {
      for (auto& a : action) a = o.policy == "random" ? static_cast<float>(policy_rng.uniform(-1, 1)) : 0.f;
    }
    e->step(action);
    // A reset row (after an episode end) carries the zero action, like the first row.
    out << row(*e, t, e->last().is_first ? std::vector<float>(action.size(), 0.f) : action).dump() << '\n';
  }
  if (!out) throw std::runtime_error("write to '" + o.out + "' failed");
  return 0;
}

CommandRegistration reg("rollout", "Step a task with a random, zero or scripted policy and write one JSON object per agent step",
                        [](CLI::App& sub) {
                          auto o = std::make_shared<RolloutOptions>();
                          add_env_options(sub, o->env, /*with_render_options=*/false);
                          sub.add_option("--policy", o->policy,
                                         "random (uniform in [-1,1]), zero, or scripted (the task's demonstration "
                                         "policy: lift_cube, turn_faucet)")
                              ->check(CLI::IsMember({"random", "zero", "scripted"}))
                              ->capture_default_str();
                          sub.add_option("--steps", o->steps, "Agent steps after the reset row")
                              ->check(CLI::NonNegativeNumber)
                              ->capture_default_str();
                          sub.add_option("--out", o->out, "Output .jsonl file")->required();
                          return [o] { return run(*o); };
                        });

}  // namespace
}  // namespace hrssm::cli
