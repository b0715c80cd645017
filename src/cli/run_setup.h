// What `hrssm train`, `eval`, `probe`, `info` and `debug` share: the run settings of a config
// (device, threads, GL backend, determinism), the env block, the env pools, and reopening a
// trained run from its logdir.
#pragma once

#include <torch/torch.h>

#include <functional>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "agent/agent.h"
#include "cli/launch.h"
#include "cli/config_flags.h"
#include "common/config.h"
#include "common/error.h"
#include "distract/spec.h"
#include "env/env_pool.h"
#include "train/driver.h"

namespace hrssm::dist {
class Group;
}  // namespace hrssm::dist

namespace hrssm::cli {

// device auto|cpu|cuda|cuda:N: auto = cuda when torch::cuda::is_available(). UsageError for
// anything else, or cuda without a CUDA device.
torch::Device resolve_device(const std::string& device);
// torch::set_num_threads(resolve_threads(n, ...)) and set_num_interop_threads(1), once per
// process (later calls only change the intra-op count). Returns the count in effect.
// The intra-op thread count of `threads` (the config key): itself when > 0; 0 = OMP_NUM_THREADS
// when that is a positive integer (as PyTorch reads it; ctest sets it per test, HRSSM_TEST_THREADS),
// else the hardware cores (at least 1).
int resolve_threads(int threads, const char* omp_num_threads, unsigned hardware_cores);
int apply_threads(int threads);

// The process-wide settings of a config: top-level device, threads and deterministic_run, and
// env.gl. Applies them and returns the device and thread count in effect.
struct RunSettings {
  torch::Device device = torch::kCPU;
  int threads = 1;
};
RunSettings apply_run_settings(const Config& config);

// The config's `env` block for its task (camera -1 = the task's own camera).
env::EnvConfig run_env_config(const Config& config);
// A pool of `count` envs of the config's task with the distraction `spec`; env i is seeded from
// the run seed's stream "<role>_env" i (role: "train" or "eval").
std::unique_ptr<env::EnvPool> make_env_pool(const Config& config, const distract::DistractionSpec& spec,
                                            const std::string& role, int count);
// The agent of a run's config, its bisimulation reward scale resolved for the run's task
// (envapi::resolve_bisim_reward_scale).
std::unique_ptr<agent::Agent> make_run_agent(const Config& config, int64_t action_dim, const torch::Device& device);
// Action dimension of a task (builds one env without rendering).
int64_t task_action_dim(const std::string& task);

// <logdir> default runs/<task>-<agent>-<seed>.
std::string default_logdir(const Config& config);

// What a training run is built from (`hrssm train`, `hrssm debug run-state`): the config's run
// settings applied, its distractions, the driver options, the "train" and "eval" env pools
// (eval_envs of them; 0 = run.envs) and the agent. UsageError for bad settings or media.
struct TrainingParts {
  RunSettings settings;
  distract::RunDistractions distractions;
  train::DriverOptions options;
  std::unique_ptr<env::EnvPool> train_envs, eval_envs;
  std::unique_ptr<agent::Agent> agent;
};
TrainingParts make_training_parts(const Config& config, int eval_envs = 0);

// Joins the process group of a data-parallel run as `place`'s rank of options.world_size, with
// options' backend and timeouts (`hrssm train`, `hrssm debug dump-step --nproc`). A rendezvous
// that cannot be made (port in use, unreachable master, world sizes that disagree) is a
// UsageError: it is the launch's settings.
std::unique_ptr<dist::Group> join_group(const train::DriverOptions& options, const RankPlace& place,
                                        const torch::Device& device);

// The saved config.yaml of a run directory; UsageError naming --logdir when it is not a
// directory, has no config.yaml, or (need_checkpoint) has no checkpoint.pt.
Config read_run_config(const std::string& logdir, bool need_checkpoint);

// A training run reopened from its logdir (config.yaml + checkpoint.pt) for `hrssm eval` and
// `hrssm probe`: the run's own config, with the command's flags applied over it.
struct TrainedRun {
  Config config;
  nlohmann::json overrides = nlohmann::json::object();  // {key: {"run": saved, "now": flag}} per changed key
  distract::DistractionSpec eval_spec;   // config distraction.eval_mode / eval_source
  std::unique_ptr<env::EnvPool> envs;    // "eval" role envs
  std::unique_ptr<agent::Agent> agent;   // with the checkpoint's weights
  nlohmann::json meta;                   // the checkpoint's counters (frames, gradient_steps, ...)
  std::string checkpoint;                // the file loaded
};

// Which checkpoint of a run a command reads: --checkpoint FILE (a path, or a file name in the
// run's checkpoints/ folder) or --at FRAMES (checkpoints/frames-<F>.pt, train/kept_checkpoints.h);
// neither: <logdir>/checkpoint.pt.
struct CheckpointChoice {
  std::string file, at;
  bool chosen() const { return !file.empty() || !at.empty(); }
};
void add_checkpoint_flags(CLI::App& sub, CheckpointChoice& c);
// The file `c` names in `logdir`. UsageError when both flags are given, --at is not a frame
// count, or a chosen file does not exist (the message lists the run's kept checkpoints).
std::string checkpoint_file(const std::string& logdir, const CheckpointChoice& c);
// `e` (a checkpoint that cannot be loaded) with the run's kept checkpoints listed.
UsageError with_kept_checkpoints(const UsageError& e, const std::string& logdir);

// The options of a command that reopens a run: --logdir (required), --set, --checkpoint / --at,
// and the flags of add_device_flags and add_distraction_flags(for_evaluation).
struct RunDirOptions {
  std::string logdir;
  std::vector<std::string> sets;
  CheckpointChoice checkpoint;
  ConfigFlags flags;
};
void add_run_dir_options(CLI::App& sub, RunDirOptions& o);

// UsageError when the logdir lacks config.yaml or the chosen checkpoint, or that checkpoint does
// not load. env_count(config) gives the number of eval envs.
TrainedRun load_trained_run(const RunDirOptions& o, const std::function<int(const Config&)>& env_count);

// What eval, probe and saliency print about the run itself: logdir, agent, task, distraction
// (the one evaluated under), overrides, the checkpoint file and its frames and gradient_steps.
nlohmann::json trained_run_summary(const TrainedRun& run, const std::string& logdir);

}  // namespace hrssm::cli
