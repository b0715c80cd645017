#include "envapi/pools.h"

#include <algorithm>
#include <thread>

#include "common/error.h"
#include "common/rng.h"
#include "env/task.h"
#include "render/renderer.h"

namespace hrssm::envapi {

std::unique_ptr<env::EnvPool> make_pool(const std::string& task, const env::EnvConfig& cfg,
                                        const distract::DistractionSpec& spec, uint64_t seed,
                                        const std::string& role, int count, int threads) {
  if (count < 1) throw UsageError("an env pool needs at least 1 env, got " + std::to_string(count));
  env::make_task(task);  // an unknown task fails here, on the caller's thread, with its message
  const Rng base(seed);
  if (threads <= 0) threads = std::max(1, std::min<int>(count, std::thread::hardware_concurrency()));
  return std::make_unique<env::EnvPool>(count, threads, [=](int i) {
    auto e = std::make_unique<env::Env>(env::make_task(task), cfg, base.fork(role + "_env", i).next_u64());
    if (spec.mode != "none")
      e->set_hook(distract::make_distraction(spec, e->task(), base.fork(role + "_distraction", i).next_u64()));
    return e;
  });
}

std::vector<std::string> apply_task_env_defaults(Config& config) {
  const env::TaskTraits traits = env::make_task(config.get<std::string>("task"))->traits();
  std::vector<std::string> from_task;
  const auto set_unless_given = [&](const std::string& key, int value) {
    if (value <= 0 || config.explicit_keys().count(key) > 0 || config.get<int>(key) == value) return;
    config.set(key, value);
    from_task.push_back(key);
  };
  set_unless_given("env.time_limit", traits.time_limit_steps);  // frames = control steps
  set_unless_given("env.action_repeat", traits.default_action_repeat);
  return from_task;
}

void resolve_bisim_reward_scale(Config& config) {
  const std::string key = "hrssm.simsr_reward_scale";
  if (config.get<double>(key) < 0) config.set(key, env::make_task(config.get<std::string>("task"))->traits().bisim_reward_scale);
}

env::EnvConfig run_env_config(const Config& config) {
  const ConfigBlock block(config, "env");
  env::EnvConfig cfg;
  const auto size = block.get<std::vector<int>>("size");
  if (size.size() != 2) throw UsageError("config env.size must be [height, width]");
  cfg.height = size[0];
  cfg.width = size[1];
  cfg.action_repeat = block.get<int>("action_repeat");
  if (cfg.action_repeat < 1) throw UsageError("config env.action_repeat must be >= 1");
  cfg.time_limit_steps = block.get<int>("time_limit");  // frames = control steps
  cfg.camera = block.get<int>("camera");  // -1: the Env takes the task's own
  const std::string quality = block.get<std::string>("quality");
  if (quality != "fast" && quality != "reference")
    throw UsageError("config env.quality must be fast or reference, not '" + quality + "'");
  cfg.reference_quality = quality == "reference";
  cfg.shadows = block.get<bool>("shadows");
  render::parse_backend(block.get<std::string>("gl"));  // applied process-wide by apply_run_settings
  block.expect_all_read();
  cfg.render = true;
  return cfg;
}

env::EnvConfig env_config(const EnvOptions& o, const std::string& task) {
  if (o.height < 1 || o.width < 1)
    throw UsageError("env size must be positive, got " + std::to_string(o.height) + "x" + std::to_string(o.width));
  if (o.action_repeat < 0)
    throw UsageError("action_repeat must be >= 1, or 0 for the task's own, got " + std::to_string(o.action_repeat));
  if (o.time_limit < 0) throw UsageError("time_limit must be >= 0, got " + std::to_string(o.time_limit));
  env::EnvConfig cfg;
  cfg.height = o.height;
  cfg.width = o.width;
  cfg.camera = o.camera;
  if (o.action_repeat > 0) {
    cfg.action_repeat = o.action_repeat;
  } else {
    const int own = env::make_task(task)->traits().default_action_repeat;
    cfg.action_repeat = own > 0 ? own : config_default<int>("env.action_repeat");
  }
  cfg.time_limit_steps = o.time_limit;
  cfg.reference_quality = o.reference_quality;
  cfg.shadows = o.shadows;
  return cfg;
}

distract::DistractionSpec distraction_spec(const EnvOptions& o) {
  distract::DistractionSpec spec;
  spec.mode = distract::parse_mode(o.distraction);
  spec.source = o.distraction_source;
  spec.color = o.distraction_color;
  spec.key = o.distraction_key;
  spec.playback = o.distraction_playback;
  spec.difficulty = o.difficulty;
  spec.width = o.width;
  spec.height = o.height;
  distract::validate(spec);
  return spec;
}

EnvOptions public_options(const env::EnvConfig& cfg, const distract::DistractionSpec& spec) {
  EnvOptions o;
  o.height = cfg.height;
  o.width = cfg.width;
  o.camera = cfg.camera;
  o.action_repeat = cfg.action_repeat;
  o.time_limit = cfg.time_limit_steps;
  o.reference_quality = cfg.reference_quality;
  o.shadows = cfg.shadows;
  o.distraction = spec.mode;
  o.distraction_source = spec.source;
  o.distraction_color = spec.color;
  o.distraction_key = spec.key;
  o.distraction_playback = spec.playback;
  o.difficulty = spec.difficulty;
  return o;
}

}  // namespace hrssm::envapi
