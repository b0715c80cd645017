#include "cli/run_setup.h"

#include <algorithm>
#include <filesystem>
#include <thread>

#include "cli/command.h"
#include "common/error.h"
#include "common/process_tuning.h"
#include "common/rng.h"
#include "env/task.h"
#include "train/checkpoint.h"

namespace hrssm::cli {

torch::Device resolve_device(const std::string& flag) {
  if (flag == "auto") return torch::cuda::is_available() ? torch::Device(torch::kCUDA) : torch::Device(torch::kCPU);
  if (flag == "cpu") return torch::kCPU;
  if (flag == "cuda" || flag.rfind("cuda:", 0) == 0) {
    if (!torch::cuda::is_available()) throw UsageError("--device " + flag + ": no CUDA device is available");
    try {
      return torch::Device(flag);
    } catch (const std::exception&) {
      throw UsageError("--device " + flag + " is not a valid device");
    }
  }
  throw UsageError("--device must be auto, cpu, cuda or cuda:N, not '" + flag + "'");
}

void add_device_options(CLI::App& sub, std::string& device, int& threads) {
  sub.add_option("--device", device, "auto (cuda when available, else cpu), cpu, cuda or cuda:N")->capture_default_str();
  sub.add_option("--threads", threads, "LibTorch intra-op threads (0 = the number of hardware cores)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
}

int apply_threads(int threads) {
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

env::EnvConfig run_env_config(const Config& config, const std::string& task) {
  env::EnvConfig cfg;
  const auto size = config.get<std::vector<int>>("size");
  if (size.size() != 2) throw UsageError("config size must be [height, width]");
  cfg.height = size[0];
  cfg.width = size[1];
  cfg.action_repeat = config.get<int>("action_repeat");
  cfg.time_limit_steps = config.get<int>("time_limit");  // frames = control steps
  // The reference renders quadruped with camera 2, every other domain with camera 0 (docs/spec.md §9).
  cfg.camera = env::make_task(task)->domain() == "quadruped" ? 2 : 0;
  cfg.render = true;
  return cfg;
}

std::unique_ptr<env::EnvPool> make_env_pool(const Config& config, const distract::DistractionSpec& spec,
                                            const std::string& role, int count) {
  const std::string task = config.get<std::string>("task");
  const env::EnvConfig cfg = run_env_config(config, task);
  const Rng base = Rng(static_cast<uint64_t>(config.get<int64_t>("seed")));
  const int threads = std::max(1, std::min<int>(count, std::thread::hardware_concurrency()));
  return std::make_unique<env::EnvPool>(count, threads, [=](int i) {
    const uint64_t seed = base.fork(role + "_env", i).next_u64();
    auto e = std::make_unique<env::Env>(env::make_task(task), cfg, seed);
    if (spec.mode != "none")
      e->set_hook(distract::make_distraction(spec, e->task(), base.fork(role + "_distraction", i).next_u64()));
    return e;
  });
}

int64_t task_action_dim(const std::string& task) {
  env::EnvConfig cfg;
  cfg.render = false;
  env::Env e(env::make_task(task), cfg, 0);
  return e.action_dim();
}

std::string default_logdir(const Config& config) {
  return "runs/" + env::canonical_task_name(config.get<std::string>("task")) + "-" +
         config.get<std::string>("agent") + "-" + std::to_string(config.get<int64_t>("seed"));
}

void add_run_dir_options(CLI::App& sub, RunDirOptions& o) {
  sub.add_option("--logdir", o.logdir, "Run directory written by `hrssm train`")->required();
  add_device_options(sub, o.device, o.threads);
  add_gl_option(sub, o.gl);
  add_distraction_options(sub, o.distraction);
}

TrainedRun load_trained_run(const RunDirOptions& o, const std::function<int(const Config&)>& env_count) {
  namespace fs = std::filesystem;
  apply_gl_option(o.gl);
  const std::string& logdir = o.logdir;
  const DistractionOptions& distraction = o.distraction;
  const fs::path config_path = fs::path(logdir) / "config.yaml";
  const fs::path checkpoint = fs::path(logdir) / "checkpoint.pt";
  if (!fs::exists(config_path)) throw UsageError("--logdir '" + logdir + "' has no config.yaml");
  if (!fs::exists(checkpoint)) throw UsageError("--logdir '" + logdir + "' has no checkpoint.pt");
  const torch::Device device = resolve_device(o.device);
  apply_threads(o.threads);
  TrainedRun run{Config::from_yaml_file(config_path.string()), {}, nullptr, nullptr, {}};
  const Config& config = run.config;
  const auto size = config.get<std::vector<int>>("size");
  // The run's own distraction unless --distraction / --eval-distraction say otherwise.
  const distract::DistractionSpec train_spec = train_distraction(
      distraction, config.get<std::string>("distraction"), config.get<double>("distracting_cs_intensity"),
      config.get<int>("total_frames"), size[1], size[0]);
  run.eval_spec = eval_distraction(distraction, train_spec);
  run.envs = make_env_pool(config, run.eval_spec, "eval", env_count(config));
  run.agent = agent::make_agent(config, run.envs->action_dim(), device);
  train::CheckpointParts parts;
  parts.modules = run.agent->checkpoint_modules();
  parts.optimizers = run.agent->checkpoint_optimizers();
  run.meta = train::load_checkpoint(checkpoint.string(), parts, device);
  return run;
}

}  // namespace hrssm::cli
