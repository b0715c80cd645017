// Command-line options shared by every command that builds environments.
#pragma once

#include <memory>
#include <string>

#include <CLI/CLI.hpp>

#include "common/config.h"
#include "env/env.h"

namespace hrssm::cli {

// Defaults from the config's defaults (task, seed, env block).
struct EnvOptions {
  std::string task = config_default<std::string>("task");
  uint64_t seed = static_cast<uint64_t>(config_default<int64_t>("seed"));
  int size = config_default<std::vector<int>>("env.size").at(0);
  int action_repeat = config_default<int>("env.action_repeat");
  int camera = config_default<int>("env.camera");  // -1 = the task's own
  std::string gl = config_default<std::string>("env.gl");
  std::string quality = config_default<std::string>("env.quality");  // fast | reference
  bool no_shadows = !config_default<bool>("env.shadows");
};

// Adds --task --seed --size --action-repeat --camera --gl --quality --no-shadows.
void add_env_options(CLI::App& sub, EnvOptions& o, bool with_render_options = true);
// Validates the options (UsageError on bad values) and applies process-wide ones (--gl).
void check_env_options(const EnvOptions& o);
env::EnvConfig env_config(const EnvOptions& o, bool render);
// A fresh env of o.task seeded with `seed`.
std::unique_ptr<env::Env> make_env(const EnvOptions& o, uint64_t seed, bool render);

}  // namespace hrssm::cli
