#include "cli/run_setup.h"

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <thread>

#include "api/acting_run.h"
#include "cli/command.h"
#include "common/error.h"
#include "common/frames.h"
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
#include "train/kept_checkpoints.h"

namespace hrssm::cli {

torch::Device resolve_device(const std::string& device) { return api::resolve_device(device); }

int resolve_threads(int threads, const char* omp_num_threads, unsigned hardware_cores) {
  if (threads > 0) return threads;
  if (omp_num_threads != nullptr) {
    char* end = nullptr;
    const long n = std::strtol(omp_num_threads, &end, 10);
    if (end != omp_num_threads && *end == '\0' && n > 0 && n <= 4096) return static_cast<int>(n);
  }
  return static_cast<int>(std::max(1u, hardware_cores));
}

int apply_threads(int threads) {
  if (threads < 0) throw UsageError("threads must be >= 0, got " + std::to_string(threads));
  const int n = resolve_threads(threads, std::getenv("OMP_NUM_THREADS"), std::thread::hardware_concurrency());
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

std::unique_ptr<agent::Agent> make_run_agent(const Config& config, int64_t action_dim, const torch::Device& device) {
  Config resolved = config;
  envapi::resolve_bisim_reward_scale(resolved);
  return agent::make_agent(resolved, action_dim, device);
}

int64_t task_action_dim(const std::string& task) { return task_action_spec(task).dim; }

std::string default_logdir(const Config& config) {
  return "runs/" + env::canonical_task_name(config.get<std::string>("task")) + "-" +
         config.get<std::string>("agent") + "-" + std::to_string(config.get<int64_t>("seed"));
}

void add_checkpoint_flags(CLI::App& sub, CheckpointChoice& c) {
  sub.add_option("--checkpoint", c.file,
                 "Read this checkpoint instead of <logdir>/checkpoint.pt: a path, or a file name in the run's "
                 "checkpoints/ folder (e.g. frames-100000.pt)");
  sub.add_option("--at", c.at,
                 "Read the checkpoint kept at this many frames (run.keep_checkpoints): checkpoints/frames-<F>.pt; "
                 "1e5 is 100000");
}

std::string checkpoint_file(const std::string& logdir, const CheckpointChoice& c) {
  namespace fs = std::filesystem;
  if (!c.file.empty() && !c.at.empty()) throw UsageError("give --checkpoint or --at, not both");
  if (!c.chosen()) return (fs::path(logdir) / kRunCheckpointFile).string();
  std::string path;
  if (!c.at.empty()) {
    path = train::kept_checkpoint_path(logdir, parse_frames(c.at, "--at"));
  } else {
    const fs::path given(c.file);
    const fs::path kept = fs::path(logdir) / train::kKeptCheckpointDir / given;
    path = (fs::exists(given) || given.has_parent_path() || !fs::exists(kept)) ? given.string() : kept.string();
  }
  if (!fs::is_regular_file(path))
    throw UsageError("checkpoint '" + path + "' does not exist; " + train::describe_kept_checkpoints(logdir));
  return path;
}

UsageError with_kept_checkpoints(const UsageError& e, const std::string& logdir) {
  return UsageError(std::string(e.what()) + "\n" + train::describe_kept_checkpoints(logdir));
}

void add_run_dir_options(CLI::App& sub, RunDirOptions& o) {
  sub.add_option("--logdir", o.logdir, "Run directory written by `hrssm train` (its config.yaml is the default of every setting)")
      ->required();
  sub.add_option("--set", o.sets, "Config override key=value over the run's config.yaml (repeatable)");
  add_checkpoint_flags(sub, o.checkpoint);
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
  p.agent = make_run_agent(config, p.train_envs->action_dim(), p.settings.device);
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
  TrainedRun run;
  run.config = read_run_config(o.logdir, /*need_checkpoint=*/!o.checkpoint.chosen());
  run.checkpoint = checkpoint_file(o.logdir, o.checkpoint);
  ConfigChanges changed = apply_overrides(run.config, o.sets);
  for (auto& c : o.flags.apply(run.config)) changed.push_back(std::move(c));
  for (const auto& [key, values] : changed) run.overrides[key] = {{"run", values.first}, {"now", values.second}};
  const RunSettings settings = apply_run_settings(run.config);
  run.eval_spec = distract::distractions_from_config(run.config).eval;
  run.envs = make_env_pool(run.config, run.eval_spec, "eval", env_count(run.config));
  run.agent = make_run_agent(run.config, run.envs->action_dim(), settings.device);
  try {
    run.meta = train::load_checkpoint(run.checkpoint, train::checkpoint_parts(*run.agent), settings.device);
  } catch (const UsageError& e) {
    if (!o.checkpoint.chosen()) throw;
    throw with_kept_checkpoints(e, o.logdir);
  }
  return run;
}

nlohmann::json trained_run_summary(const TrainedRun& run, const std::string& logdir) {
  nlohmann::json j;
  j["logdir"] = logdir;
  j["agent"] = run.agent->name();
  j["task"] = run.config.get<std::string>("task");
  j["distraction"] = distract::describe(run.eval_spec);
  j["overrides"] = run.overrides;  // settings that differ from the run's config.yaml
  // The file read when it is not checkpoint.pt, relative to the logdir when inside it.
  const std::string inside = std::filesystem::path(run.checkpoint).lexically_relative(logdir).string();
  if (inside != kRunCheckpointFile) j["checkpoint"] = inside.empty() || inside.rfind("..", 0) == 0 ? run.checkpoint : inside;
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
