// `hrssm info`: parameter counts of an agent per module and in total, as JSON (docs/spec.md §10).
#include <cstdio>

#include "agent/agent.h"
#include "cli/command.h"
#include "cli/run_setup.h"
#include "env/task.h"
#include "common/config.h"

namespace hrssm::cli {
namespace {

struct InfoOptions {
  std::string agent = "dreamerv3";
  std::vector<std::string> presets;
  std::string task = "walker_walk";
  std::vector<std::string> sets;
};

int run(const InfoOptions& o) {
  Config config = Config::load(o.presets, o.sets);
  config.set("agent", o.agent);
  config.set("task", o.task);
  const int64_t action_dim = task_action_dim(o.task);
  torch::NoGradGuard no_grad;
  auto agent = agent::make_agent(config, action_dim, torch::kCPU);
  nlohmann::json out = agent->report();
  out["task"] = env::canonical_task_name(o.task);
  out["action_dim"] = action_dim;
  out["presets"] = o.presets;
  std::printf("%s\n", out.dump(2).c_str());
  return 0;
}

CommandRegistration reg("info", "Print an agent's parameter counts per module and in total (JSON)",
                        [](CLI::App& sub) {
                          auto o = std::make_shared<InfoOptions>();
                          sub.add_option("--agent", o->agent, "Agent: dreamerv3 (alias dreamer) or an HRSSM variant")
                              ->capture_default_str();
                          sub.add_option("--preset", o->presets, "Config presets (paper, small, debug); repeatable")
                              ->take_all();
                          sub.add_option("--task", o->task, "Task (sets the action dimension)")->capture_default_str();
                          sub.add_option("--set", o->sets, "Config override key=value (repeatable)");
                          return [o] { return run(*o); };
                        });

}  // namespace
}  // namespace hrssm::cli
