#include "cli/run_setup.h"

#include <algorithm>
#include <filesystem>
#include <thread>

#include "api/acting_run.h"
#include "cli/command.h"
#include "common/error.h"
#include "common/run_dir.h"
#include "common/process_tuning.h"
#include "common/rng.h"
#include "dist/group.h"
#include "env/task.h"
#include "envapi/pools.h"
#include "hrssm/env.h"
#include "nn/cuda_setup.h"
#include "nn/matmul.h"
#include "nn/norm.h"
#include "render/renderer.h"
#include "train/checkpoint.h"

namespace hrssm::cli {

torch::Device resolve_device(const std::string& device) { return api::resolve_device(device); }

int apply_threads(int threads) {
  if (threads < 0) throw UsageError("threads must be >= 0, got " + std::to_string(threads));
  const int n = threads > 0 ? threads : std::max(1u, std::thread::hardware_concurrency());
  static bool interop_set = false;
  if (!interop_set) {
    interop_set = true;
    try {
      torch::set_num_interop_threads(1);  // the training step is one stream of ops
    } catch (const std::exception&) {
      // Already started by earlier torch work: keep its setting.
    }
  }
  configure_blas_threads();
  torch::set_num_threads(n);
  return n;
}

RunSettings apply_run_settings(const Config& config) {
  // Before the first CUDA operation: cuBLAS reads its workspace setting once, and without it
  // deterministic_run warns at every cuBLAS call; any warning repeated per kernel prints once.
  nn::set_cublas_workspace_default();
  nn::print_each_warning_once();
  apply_gl_option(config.get<std::string>("env.gl"));
  RunSettings s;
  s.device = resolve_device(config.get<std::string>("device"));
  s.threads = apply_threads(config.get<int>("threads"));
  nn::set_cpu_matmul(nn::parse_cpu_matmul(config.get<std::string>("cpu_matmul")));
  nn::set_cpu_norm(nn::parse_cpu_norm(config.get<std::string>("cpu_norm")));
  // The reference sets torch.use_deterministic_algorithms(True) (docs/spec.md §1.1). Warn-only:
  // an op without a deterministic kernel (some CUDA backward passes) warns instead of failing.
  at::globalContext().setDeterministicAlgorithms(config.get<bool>("deterministic_run"), /*warn_only=*/true);
  return s;
}

env::EnvConfig run_env_config(const Config& config) { return envapi::run_env_config(config); }

std::unique_ptr<env::EnvPool> make_env_pool(const Config& config, const distract::DistractionSpec& spec,
                                            const std::string& role, int count) {
  return envapi::make_pool(config.get<std::string>("task"), run_env_config(config), spec,
                           static_cast<uint64_t>(config.get<int64_t>("seed")), role, count);
}

int64_t task_action_dim(const std::string& task) { return task_action_spec(task).dim; }

std::string default_logdir(const Config& config) {
  return "runs/" + env::canonical_task_name(config.get<std::string>("task")) + "-" +
         config.get<std::string>("agent") + "-" + std::to_string(config.get<int64_t>("seed"));
}

void add_run_dir_options(CLI::App& sub, RunDirOptions& o) {
  sub.add_option("--logdir", o.logdir, "Run directory written by `hrssm train` (its config.yaml is the default of every setting)")
      ->required();
  sub.add_option("--set", o.sets, "Config override key=value over the run's config.yaml (repeatable)");
  add_device_flags(sub, o.flags);
  add_distraction_flags(sub, o.flags, /*eval_flags=*/true, /*for_evaluation=*/true);
}

TrainingParts make_training_parts(const Config& config, int eval_envs) {
  TrainingParts p;
  p.settings = apply_run_settings(config);
  p.distractions = distract::distractions_from_config(config);
  p.options = train::DriverOptions::from_config(config);
  p.train_envs = make_env_pool(config, p.distractions.train, "train", p.options.envs);
  p.eval_envs = make_env_pool(config, p.distractions.eval, "eval", eval_envs > 0 ? eval_envs : p.options.envs);
  p.agent = agent::make_agent(config, p.train_envs->action_dim(), p.settings.device);
  return p;
}

Config read_run_config(const std::string& logdir, bool need_checkpoint) {
  namespace fs = std::filesystem;
  if (!fs::is_directory(logdir)) throw UsageError("--logdir '" + logdir + "' is not a directory");
  const fs::path config_path = fs::path(logdir) / kRunConfigFile;
  if (!fs::exists(config_path)) throw UsageError("--logdir '" + logdir + "' has no config.yaml");
  if (need_checkpoint && !fs::exists(fs::path(logdir) / kRunCheckpointFile))
    throw UsageError("--logdir '" + logdir + "' has no checkpoint.pt");
  return Config::from_yaml_file(config_path.string());
}

TrainedRun load_trained_run(const RunDirOptions& o, const std::function<int(const Config&)>& env_count) {
  const std::string checkpoint = (std::filesystem::path(o.logdir) / kRunCheckpointFile).string();
  TrainedRun run;
  run.config = read_run_config(o.logdir, /*need_checkpoint=*/true);
  ConfigChanges changed = apply_overrides(run.config, o.sets);
  for (auto& c : o.flags.apply(run.config)) changed.push_back(std::move(c));
  for (const auto& [key, values] : changed) run.overrides[key] = {{"run", values.first}, {"now", values.second}};
  const RunSettings settings = apply_run_settings(run.config);
  run.eval_spec = distract::distractions_from_config(run.config).eval;
  run.envs = make_env_pool(run.config, run.eval_spec, "eval", env_count(run.config));
  run.agent = agent::make_agent(run.config, run.envs->action_dim(), settings.device);
  train::CheckpointParts parts;
  parts.modules = run.agent->checkpoint_modules();
  parts.optimizers = run.agent->checkpoint_optimizers();
  run.meta = train::load_checkpoint(checkpoint, parts, settings.device);
  return run;
}

nlohmann::json trained_run_summary(const TrainedRun& run, const std::string& logdir) {
  nlohmann::json j;
  j["logdir"] = logdir;
  j["agent"] = run.agent->name();
  j["task"] = run.config.get<std::string>("task");
  j["distraction"] = distract::describe(run.eval_spec);
  j["overrides"] = run.overrides;  // settings that differ from the run's config.yaml
  j["frames"] = run.meta.value("frames", int64_t{0});
  j["gradient_steps"] = run.meta.value("gradient_steps", int64_t{0});
  return j;
}

std::unique_ptr<dist::Group> join_group(const train::DriverOptions& options, const RankPlace& place,
                                        const torch::Device& device) {
  dist::GroupOptions g;
  g.rank = place.rank;
  g.world_size = options.world_size;
  g.master_addr = place.master_addr;
  g.master_port = place.master_port;
  g.backend = options.backend;
  g.device = device;
  g.connect_timeout = std::chrono::milliseconds(static_cast<int64_t>(options.connect_timeout_seconds * 1000));
  g.timeout = std::chrono::milliseconds(static_cast<int64_t>(options.timeout_seconds * 1000));
  try {
    return dist::Group::connect(g);
  } catch (const dist::DistError& e) {
    // A rendezvous that cannot be made is the launch's settings (address, port, world size).
    throw UsageError(std::string("data-parallel rendezvous: ") + e.what());
  }
}

}  // namespace hrssm::cli
