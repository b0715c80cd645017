// `hrssm info`: parameter counts of an agent per module and in total, as JSON (docs/spec.md §10).
#include <cstdio>

#include "agent/agent.h"
#include "cli/command.h"
#include "cli/config_flags.h"
#include "cli/run_setup.h"
#include "env/task.h"
#include "common/config.h"

namespace hrssm::cli {
namespace {

struct InfoOptions {
  std::vector<std::string> presets;
  std::vector<std::string> sets;
  ConfigFlags flags;  // --agent --task
};

int run(const InfoOptions& o) {
  Config config = Config::load(o.presets, o.sets);
  o.flags.apply(config);
  const std::string task = config.get<std::string>("task");
  const int64_t action_dim = task_action_dim(task);
  torch::NoGradGuard no_grad;
  auto agent = agent::make_agent(config, action_dim, torch::kCPU);
  nlohmann::json out = agent->report();
  out["task"] = env::canonical_task_name(task);
  out["action_dim"] = action_dim;
  out["presets"] = o.presets;
  std::printf("%s\n", out.dump(2).c_str());
  return 0;
}

CommandRegistration reg("info", "Print an agent's parameter counts per module and in total (JSON)",
                        [](CLI::App& sub) {
                          auto o = std::make_shared<InfoOptions>();
                          o->flags.add(sub, "--agent", "agent", "Agent: hrssm, an ablation, or dreamerv3 (alias dreamer)");
                          sub.add_option("--preset", o->presets, "Config presets (paper, small, debug, maniskill, maniskill_small); repeatable")
                              ->take_all();
                          o->flags.add(sub, "--task", "task", "Task (sets the action dimension)");
                          sub.add_option("--set", o->sets, "Config override key=value (repeatable)");
                          return [o] { return run(*o); };
                        });

}  // namespace
}  // namespace hrssm::cli
