// `hrssm saliency`: Grad-CAM maps of where a trained run's encoder looks, over evaluation
// episodes (train/saliency.h): OUT/frame_NNNN.png per observation and OUT/saliency.mp4, then
// a JSON summary line on stdout.
#include <cstdio>

#include "agent/agent.h"
#include "cli/command.h"
#include "cli/run_setup.h"
#include "common/config.h"
#include "common/error.h"
#include "train/saliency.h"

namespace hrssm::cli {
namespace {

struct SaliencyCommandOptions {
  RunDirOptions run;
  std::string out;
  std::string target = "reward";
  train::SaliencyOptions saliency;
};

int run(const SaliencyCommandOptions& o) {
  train::SaliencyOptions so = o.saliency;
  so.target = train::parse_saliency_target(o.target);  // before loading: a bad value writes nothing
  so.out_dir = o.out;
  const TrainedRun run = load_trained_run(o.run, [](const Config&) { return 1; });
  std::fprintf(stderr, "saliency: %s (%s) on %s, target %s, %d episode(s) -> %s\n", o.run.logdir.c_str(),
               run.agent->name().c_str(), distract::describe(run.eval_spec).c_str(), o.target.c_str(), so.episodes,
               o.out.c_str());
  nlohmann::json out = train::render_saliency(*run.agent, *run.envs, so).to_json();
  out.update(trained_run_summary(run, o.run.logdir));  // "frames" here: what the run trained on
  out["out"] = o.out;
  out["target"] = train::saliency_target_name(so.target);
  std::printf("%s\n", out.dump().c_str());
  return 0;
}

CommandRegistration reg("saliency",
                        "Grad-CAM maps of where a trained run's encoder looks (reward or value target) over "
                        "eval episodes: OUT/frame_NNNN.png and OUT/saliency.mp4",
                        [](CLI::App& sub) {
                          auto o = std::make_shared<SaliencyCommandOptions>();
                          sub.footer(
                              "Every setting is the run's (its config.yaml); --distraction renders under another "
                              "distraction than the run's, and the JSON's \"overrides\" lists what differs.");
                          add_run_dir_options(sub, o->run);
                          sub.add_option("--out", o->out, "Output folder (created)")->required();
                          sub.add_option("--episodes", o->saliency.episodes, "Episodes to play")
                              ->check(CLI::PositiveNumber)
                              ->capture_default_str();
                          sub.add_option("--target", o->target,
                                         "What the map explains: reward (the reward head's prediction) or value "
                                         "(the critic's)")
                              ->capture_default_str();
                          sub.add_option("--scale", o->saliency.scale, "Upscaling of the written frames (nearest)")
                              ->check(CLI::PositiveNumber)
                              ->capture_default_str();
                          sub.add_option("--alpha", o->saliency.alpha, "Weight of the heat map in the blend")
                              ->check(CLI::Range(0.0, 1.0))
                              ->capture_default_str();
                          return [o] { return run(*o); };
                        });

}  // namespace
}  // namespace hrssm::cli
