#include "cli/env_options.h"

#include "cli/command.h"
#include "common/error.h"

namespace hrssm::cli {

void add_env_options(CLI::App& sub, EnvOptions& o, bool with_render_options) {
  sub.add_option("--task", o.task, "Task name (see `hrssm tasks`; dmc_ prefixes and cup_catch accepted)")
      ->capture_default_str();
  sub.add_option("--seed", o.seed, "Run seed: every random stream derives from it")->capture_default_str();
  sub.add_option("--action-repeat", o.action_repeat, "Control steps per agent step (rewards summed)")
      ->check(CLI::Range(1, 100))
      ->capture_default_str();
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

env::EnvConfig env_config(const EnvOptions& o, bool render) {
  env::EnvConfig cfg;
  cfg.width = cfg.height = o.size;
  cfg.action_repeat = o.action_repeat;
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
