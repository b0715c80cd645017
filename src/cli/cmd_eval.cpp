// `hrssm eval`: evaluation episodes of a trained run (its checkpoint and config.yaml) with the
// deterministic policy; prints a JSON summary, optionally writes one mp4 per episode.
#include <algorithm>
#include <cstdio>
#include <filesystem>

#include "agent/agent.h"
#include "cli/command.h"
#include "cli/distraction_options.h"
#include "cli/run_setup.h"
#include "common/error.h"
#include "train/checkpoint.h"
#include "train/config.h"
#include "train/evaluate.h"

namespace hrssm::cli {
namespace {

namespace fs = std::filesystem;

struct EvalCommandOptions {
  std::string logdir;
  int episodes = 10;
  int envs = 0;  // 0 = config envs
  bool video = false;
  std::string video_dir;
  bool sample = false;
  std::string device = "auto";
  int threads = 0;
  std::string gl = "auto";
  DistractionOptions distraction;
};

int run(const EvalCommandOptions& o) {
  apply_gl_option(o.gl);
  const fs::path logdir(o.logdir);
  const fs::path config_path = logdir / "config.yaml";
  const fs::path checkpoint = logdir / "checkpoint.pt";
  if (!fs::exists(config_path)) throw UsageError("--logdir '" + o.logdir + "' has no config.yaml");
  if (!fs::exists(checkpoint)) throw UsageError("--logdir '" + o.logdir + "' has no checkpoint.pt");
  const torch::Device device = resolve_device(o.device);
  apply_threads(o.threads);
  const train::Config config = train::Config::from_yaml_file(config_path.string());

  const auto size = config.get<std::vector<int>>("size");
  // Evaluate in the run's own distraction unless --distraction / --eval-distraction say otherwise.
  const distract::DistractionSpec train_spec = train_distraction(
      o.distraction, config.get<std::string>("distraction"), config.get<double>("distracting_cs_intensity"),
      config.get<int>("total_frames"), size[1], size[0]);
  const distract::DistractionSpec spec = eval_distraction(o.distraction, train_spec);
  const int envs = o.envs > 0 ? o.envs : std::min(config.get<int>("envs"), o.episodes);
  auto pool = make_env_pool(config, spec, "eval", envs);
  auto agent = agent::make_agent(config, pool->action_dim(), device);
  train::CheckpointParts parts;
  parts.modules = agent->checkpoint_modules();
  parts.optimizers = agent->checkpoint_optimizers();
  const nlohmann::json meta = train::load_checkpoint(checkpoint.string(), parts, device);

  train::EvalOptions eo;
  eo.episodes = o.episodes;
  eo.training_policy = o.sample;
  if (o.video) eo.video_dir = o.video_dir.empty() ? (logdir / "eval_videos").string() : o.video_dir;
  const train::EvalResult result = train::evaluate(*agent, *pool, eo);
  nlohmann::json out = result.to_json();
  out["logdir"] = o.logdir;
  out["agent"] = agent->name();
  out["task"] = config.get<std::string>("task");
  out["distraction"] = distract::describe(spec);
  out["frames"] = meta.value("frames", int64_t{0});
  out["gradient_steps"] = meta.value("gradient_steps", int64_t{0});
  std::printf("%s\n", out.dump().c_str());
  return 0;
}

CommandRegistration reg("eval", "Evaluate a trained run (deterministic policy) and print a JSON summary",
                        [](CLI::App& sub) {
                          auto o = std::make_shared<EvalCommandOptions>();
                          sub.add_option("--logdir", o->logdir, "Run directory written by `hrssm train`")->required();
                          sub.add_option("--episodes", o->episodes, "Evaluation episodes")
                              ->check(CLI::PositiveNumber)
                              ->capture_default_str();
                          sub.add_option("--envs", o->envs, "Parallel eval envs (0 = min(config envs, episodes))")
                              ->check(CLI::NonNegativeNumber)
                              ->capture_default_str();
                          sub.add_flag("--video", o->video, "Write one mp4 per episode (default <logdir>/eval_videos)");
                          sub.add_option("--video-dir", o->video_dir, "Folder for --video");
                          sub.add_flag("--sample", o->sample, "Sample actions instead of the actor's mode");
                          add_device_options(sub, o->device, o->threads);
                          add_gl_option(sub, o->gl);
                          add_distraction_options(sub, o->distraction);
                          return [o] { return run(*o); };
                        });

}  // namespace
}  // namespace hrssm::cli
