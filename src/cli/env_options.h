// Command-line options shared by every command that builds environments.
#pragma once

#include <memory>
#include <string>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "common/config.h"
#include "env/env.h"

namespace hrssm::cli {

// Defaults from the config's defaults (task, seed, env block).
struct EnvOptions {
  std::string task = config_default<std::string>("task");
  uint64_t seed = static_cast<uint64_t>(config_default<int64_t>("seed"));
  int size = config_default<std::vector<int>>("env.size").at(0);
  int action_repeat = 0;  // 0 = the task's (EpisodeSettings)
  int camera = config_default<int>("env.camera");  // -1 = the task's own
  std::string gl = config_default<std::string>("env.gl");
  std::string quality = config_default<std::string>("env.quality");  // fast | reference
  bool no_shadows = !config_default<bool>("env.shadows");
};

// Adds --task --seed --size --action-repeat --camera --gl --quality --no-shadows.
void add_env_options(CLI::App& sub, EnvOptions& o, bool with_render_options = true);
// Validates the options (UsageError on bad values) and applies process-wide ones (--gl).
void check_env_options(const EnvOptions& o);

// The episode an env of these options plays, settled the way `hrssm train` settles a new run's
// (envapi::apply_task_env_defaults): --action-repeat when given, else the task's own repeat
// (1 for lift_cube and turn_faucet) or the config default (2); the task's time limit.
struct EpisodeSettings {
  int action_repeat = 0;
  int time_limit = 0;  // control steps
  // Where each came from: "task", "--action-repeat" or "default" (the config's).
  std::string action_repeat_from, time_limit_from;
  // {"action_repeat": n, "time_limit": n, "set_by": {"action_repeat": ..., "time_limit": ...}}
  nlohmann::json to_json() const;
};
EpisodeSettings episode_settings(const EnvOptions& o);

env::EnvConfig env_config(const EnvOptions& o, bool render);
// A fresh env of o.task seeded with `seed`.
std::unique_ptr<env::Env> make_env(const EnvOptions& o, uint64_t seed, bool render);

}  // namespace hrssm::cli
