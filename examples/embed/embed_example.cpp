// embed_example POLICY_FILE TASK: one episode of TASK with a policy `hrssm export` wrote, through
// hrssm's public API only. The env uses the run's settings (frame size, camera, action repeat,
// distraction) and its seed; the last line printed is {"return": R, "steps": N, ...}.
#include <cstdio>
#include <exception>
#include <string>
#include <vector>

#include <hrssm/env.h>
#include <hrssm/policy.h>

namespace {

struct Episode {
  double ret = 0.0;
  int steps = 0;
};

Episode play(hrssm::Policy& policy, hrssm::EnvPool& envs) {
  Episode e;
  std::vector<float> action(policy.action_dim());
  envs.reset();
  policy.reset();
  while (true) {
    policy.act(envs.images().data(), 1, envs.is_first().data(), action.data());
    envs.step(action.data());
    e.ret += envs.rewards()[0];
    ++e.steps;
    if (envs.is_last()[0]) return e;
  }
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: %s POLICY_FILE TASK\n", argv[0]);
    return 2;
  }
  try {
    hrssm::PolicyOptions options;
    options.threads = 1;
    hrssm::Policy policy = hrssm::load_policy(argv[1], options);
    hrssm::EnvPool envs(argv[2], policy.env_options(), 1, policy.run_seed());
    if (envs.action_spec().dim != policy.action_dim()) {
      std::fprintf(stderr, "task %s has %d action dimensions, the policy %d\n", argv[2], envs.action_spec().dim,
                   policy.action_dim());
      return 2;
    }
    const Episode e = play(policy, envs);
    std::printf("{\"return\": %.17g, \"steps\": %d, \"task\": \"%s\", \"agent\": \"%s\", \"hrssm\": \"%s\"}\n", e.ret,
                e.steps, envs.task().c_str(), policy.agent().c_str(), hrssm::version());
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "embed_example: %s\n", e.what());
    return 2;
  }
}
