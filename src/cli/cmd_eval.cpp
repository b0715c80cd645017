// `hrssm eval`: evaluation episodes of a trained run (its checkpoint and config.yaml) with the
// deterministic policy; prints a JSON summary, optionally writes one mp4 per episode.
#include <algorithm>
#include <cstdio>
#include <filesystem>

#include "agent/agent.h"
#include "cli/command.h"
#include "cli/run_setup.h"
#include "common/atomic_file.h"
#include "common/config.h"
#include "common/error.h"
#include "train/evaluate.h"

namespace hrssm::cli {
namespace {

namespace fs = std::filesystem;

struct EvalCommandOptions {
  RunDirOptions run;
  int episodes = 0;  // 0 = the run's run.eval_episodes
  int envs = 0;  // 0 = config envs
  bool video = false;
  std::string video_dir;
  bool sample = false;
  std::string out;  // also write the JSON summary here (atomically)
};

int episodes_of(const EvalCommandOptions& o, const Config& run_config) {
  return o.episodes > 0 ? o.episodes : run_config.get<int>("run.eval_episodes");
}

int run(const EvalCommandOptions& o) {
  const fs::path logdir(o.run.logdir);
  // A folder that cannot hold the summary is the user's path: say so before the episodes run.
  if (!o.out.empty() && !fs::path(o.out).parent_path().empty() && !fs::is_directory(fs::path(o.out).parent_path()))
    throw UsageError("--out '" + o.out + "': no such folder");
  const TrainedRun run = load_trained_run(o.run, [&](const Config& c) {
    return o.envs > 0 ? o.envs : std::min(c.get<int>("run.envs"), episodes_of(o, c));
  });

  train::EvalOptions eo;
  eo.episodes = episodes_of(o, run.config);
  eo.training_policy = o.sample;
  if (o.video) eo.video_dir = o.video_dir.empty() ? (logdir / "eval_videos").string() : o.video_dir;
  const train::EvalResult result = train::evaluate(*run.agent, *run.envs, eo);
  nlohmann::json out = result.to_json();
  out.update(trained_run_summary(run, o.run.logdir));
  std::printf("%s\n", out.dump().c_str());
  if (!o.out.empty()) atomic_write(o.out, [&](std::ostream& f) { f << out.dump(2) << "\n"; });
  return 0;
}

CommandRegistration reg("eval", "Evaluate a trained run (deterministic policy) and print a JSON summary",
                        [](CLI::App& sub) {
                          auto o = std::make_shared<EvalCommandOptions>();
                          sub.footer(
                              "Every setting is the run's (its config.yaml); a flag or --set changes it for this "
                              "evaluation, and the JSON's \"overrides\" lists what differs from the run.");
                          add_run_dir_options(sub, o->run);
                          sub.add_option("--episodes", o->episodes, "Evaluation episodes (0 = the run's run.eval_episodes)")
                              ->check(CLI::NonNegativeNumber)
                              ->capture_default_str();
                          sub.add_option("--envs", o->envs, "Parallel eval envs (0 = min(config envs, episodes))")
                              ->check(CLI::NonNegativeNumber)
                              ->capture_default_str();
                          sub.add_flag("--video", o->video, "Write one mp4 per episode (default <logdir>/eval_videos)");
                          sub.add_option("--video-dir", o->video_dir, "Folder for --video");
                          sub.add_flag("--sample", o->sample, "Sample actions instead of the actor's mode");
                          sub.add_option("--out", o->out, "Also write the JSON summary to this file (atomically)");
                          return [o] { return run(*o); };
                        });

}  // namespace
}  // namespace hrssm::cli
