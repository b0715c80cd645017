// `hrssm probe`: plays one episode of a trained run and reports how well its world model
// predicts that episode's rewards and which actions it believes are good (train/probe.h).
#include <cstdio>

#include "agent/agent.h"
#include "cli/command.h"
#include "cli/run_setup.h"
#include "common/config.h"
#include "train/probe.h"

namespace hrssm::cli {
namespace {

struct ProbeCommandOptions {
  RunDirOptions run;
  train::ProbeOptions probe;
  int horizon = 0;  // 0 = the run's imag_horizon
};

int run(const ProbeCommandOptions& o) {
  const TrainedRun run = load_trained_run(o.run, [](const Config&) { return 1; });
  train::ProbeOptions po = o.probe;
  po.horizon = o.horizon > 0 ? o.horizon : run.config.get<int>("behavior.horizon");
  nlohmann::json out = train::probe_world_model(*run.agent, *run.envs, po).to_json();
  out.update(trained_run_summary(run, o.run.logdir));
  out["behaviour"] = po.behaviour;
  out["horizon"] = po.horizon;
  std::printf("%s\n", out.dump().c_str());
  return 0;
}

CommandRegistration reg("probe",
                        "Play one episode of a trained run and compare its world model's imagined rewards "
                        "with the real ones and across action rules (JSON)",
                        [](CLI::App& sub) {
                          auto o = std::make_shared<ProbeCommandOptions>();
                          add_run_dir_options(sub, o->run);
                          sub.add_option("--behaviour", o->probe.behaviour,
                                         "How the episode is played: mode (actor mode), sample or zero")
                              ->check(CLI::IsMember({"mode", "sample", "zero"}))
                              ->capture_default_str();
                          sub.add_option("--horizon", o->horizon, "Imagined steps per start state (0 = imag_horizon)")
                              ->check(CLI::NonNegativeNumber)
                              ->capture_default_str();
                          return [o] { return run(*o); };
                        });

}  // namespace
}  // namespace hrssm::cli
