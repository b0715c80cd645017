// Command-line options shared by every command that builds environments.
#pragma once

#include <memory>
#include <string>

#include <CLI/CLI.hpp>

#include "env/env.h"

namespace hrssm::cli {

struct EnvOptions {
  std::string task = "walker_walk";
  uint64_t seed = 0;
  int size = 64;
  int action_repeat = 2;
  int camera = 0;
  std::string gl = "auto";
  std::string quality = "fast";  // fast | reference
  bool no_shadows = false;
};

// Adds --task --seed --size --action-repeat --camera --gl --quality --no-shadows.
void add_env_options(CLI::App& sub, EnvOptions& o, bool with_render_options = true);
// Validates the options (UsageError on bad values) and applies process-wide ones (--gl).
void check_env_options(const EnvOptions& o);
env::EnvConfig env_config(const EnvOptions& o, bool render);
// A fresh env of o.task seeded with `seed`.
std::unique_ptr<env::Env> make_env(const EnvOptions& o, uint64_t seed, bool render);

}  // namespace hrssm::cli
