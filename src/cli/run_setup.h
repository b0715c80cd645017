// What `hrssm train`, `hrssm eval`, `hrssm probe` and `hrssm info` share: config assembly, device and thread
// settings, and the env pools of a run.
#pragma once

#include <torch/torch.h>

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "agent/agent.h"
#include "cli/distraction_options.h"

#include "distract/spec.h"
#include "env/env_pool.h"
#include "common/config.h"

namespace hrssm::cli {

// --device auto|cpu|cuda|cuda:N: auto = cuda when torch::cuda::is_available(). UsageError for
// anything else, or cuda without a CUDA device.
torch::Device resolve_device(const std::string& flag);
void add_device_options(CLI::App& sub, std::string& device, int& threads);
// torch::set_num_threads(n > 0 ? n : hardware cores) and set_num_interop_threads(1), once per
// process (later calls only change the intra-op count).
int apply_threads(int threads);

// env config of a run from the config keys (size, action_repeat, time_limit) for `task`.
env::EnvConfig run_env_config(const Config& config, const std::string& task);
// A pool of `count` envs of the config's task with the distraction `spec`; env i is seeded from
// the run seed's stream "<role>_env" i (role: "train" or "eval").
std::unique_ptr<env::EnvPool> make_env_pool(const Config& config, const distract::DistractionSpec& spec,
                                            const std::string& role, int count);
// Action dimension of a task (builds one env without rendering).
int64_t task_action_dim(const std::string& task);

// <logdir> default runs/<task>-<agent>-<seed>.
std::string default_logdir(const Config& config);

// A training run reopened from its logdir (config.yaml + checkpoint.pt) for `hrssm eval` and
// `hrssm probe`, with evaluation envs in the run's own distraction.
struct TrainedRun {
  Config config;
  distract::DistractionSpec eval_spec;  // the run's distraction unless the options override it
  std::unique_ptr<env::EnvPool> envs;   // "eval" role envs
  std::unique_ptr<agent::Agent> agent;  // with the checkpoint's weights
  nlohmann::json meta;                  // the checkpoint's counters (frames, gradient_steps, ...)
};

// The options of a command that reopens a run: --logdir (required), --device/--threads, --gl and
// the distraction overrides.
struct RunDirOptions {
  std::string logdir;
  std::string device = "auto";
  int threads = 0;
  std::string gl = "auto";
  DistractionOptions distraction;
};
void add_run_dir_options(CLI::App& sub, RunDirOptions& o);

// UsageError when the logdir lacks config.yaml or checkpoint.pt. Applies --gl, --device and
// --threads; env_count(config) gives the number of eval envs.
TrainedRun load_trained_run(const RunDirOptions& o, const std::function<int(const Config&)>& env_count);

}  // namespace hrssm::cli
