#include "cli/env_options.h"

#include <algorithm>

#include "cli/command.h"
#include "common/error.h"
#include "envapi/pools.h"

namespace hrssm::cli {

void add_env_options(CLI::App& sub, EnvOptions& o, bool with_render_options) {
  sub.add_option("--task", o.task, "Task name (see `hrssm tasks`; dmc_ prefixes and cup_catch accepted)")
      ->capture_default_str();
  sub.add_option("--seed", o.seed, "Run seed: every random stream derives from it")->capture_default_str();
  sub.add_option("--action-repeat", o.action_repeat,
                 "Control steps per agent step (rewards summed); default: the task's (1 for lift_cube and "
                 "turn_faucet, else " + std::to_string(config_default<int>("env.action_repeat")) + ")")
      ->check(CLI::Range(1, 100));
  if (!with_render_options) return;
  sub.add_option("--size", o.size, "Image width and height in pixels")->check(CLI::Range(8, 1024))->capture_default_str();
  sub.add_option("--camera", o.camera, "Camera id to render (-1 = the task's own)")->check(CLI::Range(-1, 1000))->capture_default_str();
  add_gl_option(sub, o.gl);
  sub.add_option("--quality", o.quality,
                 "fast: offscreen buffer of the image size, no MSAA; reference: dm_control's 640x480 buffer "
                 "with 4x MSAA")
      ->check(CLI::IsMember({"fast", "reference"}))
      ->capture_default_str();
  sub.add_flag("--no-shadows", o.no_shadows, "Render without shadows");
}

void check_env_options(const EnvOptions& o) {
  env::canonical_task_name(o.task);  // throws UsageError for unknown tasks
  apply_gl_option(o.gl);
}

nlohmann::json EpisodeSettings::to_json() const {
  return {{"action_repeat", action_repeat},
          {"time_limit", time_limit},
          {"set_by", {{"action_repeat", action_repeat_from}, {"time_limit", time_limit_from}}}};
}

EpisodeSettings episode_settings(const EnvOptions& o) {
  Config config = Config::load();
  config.set_value("task", ConfigValue::of_string(o.task));
  if (o.action_repeat > 0) config.set("env.action_repeat", o.action_repeat);
  const std::vector<std::string> from_task = envapi::apply_task_env_defaults(config);
  const auto source = [&](const std::string& key, const std::string& flag) -> std::string {
    if (std::find(from_task.begin(), from_task.end(), key) != from_task.end()) return "task";
    return config.explicit_keys().count(key) > 0 ? flag : "default";
  };
  EpisodeSettings s;
  s.action_repeat = config.get<int>("env.action_repeat");
  s.time_limit = config.get<int>("env.time_limit");
  s.action_repeat_from = source("env.action_repeat", "--action-repeat");
  s.time_limit_from = source("env.time_limit", "default");  // no flag sets it
  return s;
}

env::EnvConfig env_config(const EnvOptions& o, bool render) {
  const EpisodeSettings episode = episode_settings(o);
  env::EnvConfig cfg;
  cfg.width = cfg.height = o.size;
  cfg.action_repeat = episode.action_repeat;
  cfg.time_limit_steps = episode.time_limit;
  cfg.camera = o.camera;
  cfg.render = render;
  cfg.reference_quality = o.quality == "reference";
  cfg.shadows = !o.no_shadows;
  return cfg;
}

std::unique_ptr<env::Env> make_env(const EnvOptions& o, uint64_t seed, bool render) {
  auto env = std::make_unique<env::Env>(env::make_task(o.task), env_config(o, render), seed);
  if (env->config().camera >= env->physics().m->ncam)
    throw UsageError("task '" + o.task + "' has " + std::to_string(env->physics().m->ncam) + " cameras; --camera " +
                     std::to_string(o.camera) + " does not exist");
  return env;
}

}  // namespace hrssm::cli
