// `hrssm train`: trains an agent; running it again on the same logdir resumes.
#include <cstdio>
#include <filesystem>

#include "agent/agent.h"
#include "cli/command.h"
#include "cli/distraction_options.h"
#include "cli/run_setup.h"
#include "common/process_tuning.h"
#include "common/error.h"
#include "env/task.h"
#include "common/config.h"
#include "train/driver.h"

namespace hrssm::cli {
namespace {

struct TrainOptions {
  std::string agent = "dreamerv3";
  std::vector<std::string> presets;
  std::string task;
  double steps = -1;  // frames; < 0 = config
  std::string logdir;
  int64_t seed = -1;  // < 0 = config
  std::vector<std::string> sets;
  std::string device = "auto";
  int threads = 0;
  std::string gl = "auto";
  bool quiet = false;
  DistractionOptions distraction;
};

Config build_config(const TrainOptions& o, const torch::Device& device, int threads) {
  Config c = Config::load(o.presets, o.sets);
  c.set("agent", o.agent);
  if (!o.task.empty()) c.set("task", o.task);
  if (o.steps >= 0) c.set("steps", o.steps);
  if (o.seed >= 0) c.set("seed", o.seed);
  c.set("device", device.str());
  c.set("threads", threads);
  if (!o.distraction.mode.empty()) c.set("distraction", distract::parse_mode(o.distraction.mode));
  env::canonical_task_name(c.get<std::string>("task"));  // UsageError for unknown tasks
  return c;
}

int run(TrainOptions o) {
  apply_gl_option(o.gl);
  const torch::Device device = resolve_device(o.device);
  const int threads = apply_threads(o.threads);
  Config config = build_config(o, device, threads);
  const std::string logdir = o.logdir.empty() ? default_logdir(config) : o.logdir;
  config.set("logdir", logdir);

  const auto size = config.get<std::vector<int>>("size");
  const distract::DistractionSpec train_spec = train_distraction(
      o.distraction, config.get<std::string>("distraction"), config.get<double>("distracting_cs_intensity"),
      config.get<int>("total_frames"), size[1], size[0]);
  const distract::DistractionSpec eval_spec = eval_distraction(o.distraction, train_spec);
  const int envs = config.get<int>("envs");
  if (envs < 1) throw UsageError("config envs must be >= 1");
  auto train_envs = make_env_pool(config, train_spec, "train", envs);
  auto eval_envs = make_env_pool(config, eval_spec, "eval", envs);
  auto agent = agent::make_agent(config, train_envs->action_dim(), device);

  train::DriverOptions options = train::DriverOptions::from_config(config, logdir);
  options.progress = !o.quiet;
  train::Driver driver(options, config, *agent, *train_envs, *eval_envs);
  train::Driver::install_signal_handlers();
  if (!o.quiet)
    std::fprintf(stderr, "hrssm train: agent %s, task %s, %lld frames, device %s, %d threads (BLAS: %s), logdir %s\n",
                 agent->name().c_str(), config.get<std::string>("task").c_str(),
                 static_cast<long long>(options.steps), device.str().c_str(), threads, blas_threading().c_str(),
                 logdir.c_str());
  const int code = driver.run();
  if (!o.quiet)
    std::fprintf(stderr, "hrssm train: %s at %lld frames, %lld gradient steps%s\n",
                 code == 0 ? "done" : "stopped", static_cast<long long>(driver.frames()),
                 static_cast<long long>(driver.counters().gradient_steps), driver.resumed() ? " (resumed)" : "");
  return code;
}

CommandRegistration reg(
    "train", "Train an agent (DreamerV3 or HRSSM) from pixels; rerunning on a logdir resumes it",
    [](CLI::App& sub) {
      auto o = std::make_shared<TrainOptions>();
      sub.add_option("--agent", o->agent, "Agent: dreamerv3 (alias dreamer) or an HRSSM variant")->capture_default_str();
      sub.add_option("--preset", o->presets,
                     "Config presets applied over `defaults`, left to right (paper, small, debug); repeatable")
          ->take_all();
      sub.add_option("--task", o->task, "Task, e.g. walker_walk or dmc_cartpole_swingup (default: config task)");
      sub.add_option("--steps", o->steps, "Env frames to train for (default: config steps)");
      sub.add_option("--logdir", o->logdir, "Run directory (default runs/<task>-<agent>-<seed>)");
      sub.add_option("--seed", o->seed, "Run seed (default: config seed)");
      sub.add_option("--set", o->sets, "Config override key=value (repeatable; unknown keys are errors)");
      add_device_options(sub, o->device, o->threads);
      add_gl_option(sub, o->gl);
      sub.add_flag("--quiet", o->quiet, "No console progress lines");
      add_distraction_options(sub, o->distraction);
      return [o] { return run(*o); };
    });

}  // namespace
}  // namespace hrssm::cli
