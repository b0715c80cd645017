// `hrssm train`: trains an agent; running it again on the same logdir resumes.
//
// The run's settings are the presets, then --set, then the flags (each flag is a config key,
// see config_flags.h), saved as <logdir>/config.yaml. On resume that file is the run's settings:
// a command-line value that contradicts it is an error naming both (--override-config applies
// it), except the keys that only say where and how long the run goes on (kResumable).
//
// Data parallelism (README "Scaling out"): with dist.world_size N > 1 (`--nproc N`) and no rank
// given, this process launches N ranks of itself (cli/launch.h) and supervises them; a process
// started as a rank (torchrun's RANK etc., or --rank) joins the group (dist/group.h) and trains
// its share: its own envs, replay shard and seed streams (train::rank_seed).
#include <chrono>
#include <cstdio>
#include <filesystem>

#include "agent/agent.h"
#include "cli/command.h"
#include "cli/config_flags.h"
#include "cli/launch.h"
#include "dist/group.h"
#include "cli/run_setup.h"
#include "common/atomic_file.h"
#include "common/config.h"
#include "common/error.h"
#include "common/file_lock.h"
#include "common/run_dir.h"
#include "common/process_tuning.h"
#include "env/task.h"
#include "envapi/pools.h"
#include "train/driver.h"

namespace hrssm::cli {
namespace {

namespace fs = std::filesystem;

// Keys a resume may change without --override-config: the length of the run and where it runs,
// none of which changes what a step computes.
// The dist block's transport settings change how the ranks talk, not what a step computes.
const std::vector<std::string> kResumable = {"run.steps", "device", "threads", "env.gl", "logdir",
                                             "dist.backend", "dist.bucket_mb", "dist.timeout", "dist.connect_timeout"};

struct TrainOptions {
  std::vector<std::string> presets;
  std::vector<std::string> sets;
  std::string logdir;
  bool quiet = false;
  bool override_config = false;
  bool print_config = false;
  bool allow_replay_reset = false;
  int rank = -1, world_size = -1;  // --rank, --world-size (-1: not given)
  std::string master;              // --master HOST:PORT
  ConfigFlags flags;
};

Config command_line_config(const TrainOptions& o) {
  Config c = Config::load(o.presets, o.sets);
  o.flags.apply(c);
  if (!o.logdir.empty()) c.set("logdir", o.logdir);
  env::canonical_task_name(c.get<std::string>("task"));  // UsageError for unknown tasks
  return c;
}

bool resumable(const std::string& key) {
  return std::find(kResumable.begin(), kResumable.end(), key) != kResumable.end();
}

// The saved config with the command line's explicit values applied; UsageError listing every
// contradiction unless `override_config`.
Config resumed_config(const Config& saved, const Config& command, bool override_config, const std::string& path) {
  Config out = saved;
  std::string conflicts;
  for (const auto& key : command.explicit_keys()) {
    const ConfigValue& now = command.value(key);
    if (saved.value(key) == now) continue;
    if (!resumable(key) && !override_config)
      conflicts += "\n  " + key + ": " + saved.value(key).to_yaml() + " in " + path + ", " + now.to_yaml() +
                   " on the command line";
    out.set_value(key, now);
  }
  if (!conflicts.empty())
    throw UsageError("cannot resume: the command line contradicts the run's saved settings:" + conflicts +
                     "\nrerun without those values to resume the run as it was, or add --override-config to change them");
  return out;
}

// One `hrssm train` per logdir: a second one would interleave checkpoints and replay chunks.
// (The lock goes with the process, so a killed run leaves nothing to clean up.)
std::unique_ptr<FileLock> lock_logdir(const std::string& logdir) {
  fs::create_directories(logdir);
  const std::string path = (fs::path(logdir) / kRunLockFile).string();
  auto lock = FileLock::try_acquire(path);
  if (!lock) {
    const auto pid = lock_holder_pid(path);
    throw UsageError("logdir '" + logdir + "' is in use by another hrssm train" +
                     (pid ? " (pid " + std::to_string(*pid) + ")" : std::string()) +
                     "; wait for it to finish or stop it first");
  }
  return lock;
}

// Hidden temporaries that a killed run left beside its checkpoint (never under a final name:
// see common/atomic_file.h); safe to delete while this process holds the logdir's lock. (A
// killed replay save leaves a partial slot folder instead, which the next save replaces.)
size_t remove_interrupted_writes(const std::string& logdir) { return remove_temp_files(logdir).size(); }

// The config a rank builds its parts from: its own seed (rank 0 keeps the run's) and, with
// several GPUs on its machine, the GPU of its local rank.
Config rank_config(const Config& config, const RankPlace& place) {
  Config c = config;
  const int rank = std::max(place.rank, 0);
  c.set("seed", static_cast<int64_t>(train::rank_seed(static_cast<uint64_t>(config.get<int64_t>("seed")), rank)));
  const std::string device = config.get<std::string>("device");
  if (place.rank >= 0 && (device == "auto" || device == "cuda") && torch::cuda::device_count() > 1)
    c.set("device", "cuda:" + std::to_string(place.local_rank % static_cast<int>(torch::cuda::device_count())));
  return c;
}

int run(const TrainOptions& o) {
  Config config = command_line_config(o);
  RankPlace place = rank_place(o.rank, o.world_size, o.master);
  if (place.world_size > 0) {
    const bool given = config.explicit_keys().count("dist.world_size") > 0;
    if (given && config.get<int>("dist.world_size") != place.world_size)
      throw UsageError("the world size " + std::to_string(place.world_size) + " (WORLD_SIZE or --world-size) " +
                       "contradicts --nproc / dist.world_size " + std::to_string(config.get<int>("dist.world_size")));
    config.set("dist.world_size", place.world_size);
  }
  if (config.get<std::string>("logdir").empty()) config.set("logdir", default_logdir(config));
  const std::string logdir = config.get<std::string>("logdir");
  if (fs::exists(logdir) && !fs::is_directory(logdir)) throw UsageError("logdir '" + logdir + "' is not a directory");
  const fs::path saved_path = fs::path(logdir) / kRunConfigFile;
  // A new run takes its task's episode settings where the command line gave none; a resumed
  // one has them in its config.yaml (and an older run keeps what it was started with).
  if (!fs::exists(saved_path)) envapi::apply_task_env_defaults(config);
  train::DriverOptions::from_config(config);  // bad run settings are refused before the logdir exists
  if (o.print_config || place.rank < 0) {
    // The config.yaml this command trains with: the command line's, or the resumed run's.
    const Config effective = fs::exists(saved_path) ? resumed_config(Config::from_yaml_file(saved_path.string()), config,
                                                                     o.override_config, saved_path.string())
                                                    : config;
    if (o.print_config) {
      std::fputs(effective.to_yaml().c_str(), stdout);
      return 0;  // nothing written: no logdir, no lock
    }
    // Not started as a rank: the world size of the command line, or of the run being resumed.
    const int world = effective.get<int>("dist.world_size");
    if (world > 1) {
      train::DriverOptions::from_config(effective);
      return launch_local(world);
    }
  }
  const bool lead = place.rank <= 0;  // rank 0 (or the only process) owns the logdir's files
  const bool fresh = !fs::exists(logdir);
  std::unique_ptr<FileLock> lock;
  size_t stale = 0;
  if (lead) {
    lock = lock_logdir(logdir);
    stale = remove_interrupted_writes(logdir);
  }
  TrainingParts s;
  try {
    if (fs::exists(saved_path))
      config = resumed_config(Config::from_yaml_file(saved_path.string()), config, o.override_config, saved_path.string());
    s = make_training_parts(rank_config(config, place));
  } catch (const UsageError&) {
    if (fresh && lead) fs::remove_all(logdir);  // bad input leaves nothing behind
    throw;
  }

  s.options.progress = !o.quiet && lead;
  s.options.allow_replay_reset = o.allow_replay_reset;
  s.options.rank = std::max(place.rank, 0);
  std::unique_ptr<dist::Group> group;
  if (s.options.world_size > 1) group = join_group(s.options, place, s.settings.device);
  train::Driver driver(s.options, config, *s.agent, *s.train_envs, *s.eval_envs, group.get());
  train::Driver::install_signal_handlers();
  if (!o.quiet && lead && group)
    std::fprintf(stderr, "hrssm train: %d ranks (%s), %lld sequences per rank and gradient step\n",
                 group->size(), group->backend().c_str(), static_cast<long long>(s.options.rank_batch()));
  if (!o.quiet && lead)
    std::fprintf(stderr,
                 "hrssm train: agent %s, task %s, %lld frames, device %s, %d threads (BLAS: %s, malloc: %s), distraction %s, logdir %s\n",
                 s.agent->name().c_str(), config.get<std::string>("task").c_str(), static_cast<long long>(s.options.steps),
                 s.settings.device.str().c_str(), s.settings.threads, blas_threading().c_str(), malloc_description().c_str(),
                 distract::describe(s.distractions.train).c_str(), logdir.c_str());
  if (!o.quiet && lead && stale > 0)
    std::fprintf(stderr, "hrssm train: removed %zu unfinished temporary file(s) of an interrupted run\n", stale);
  const int code = driver.run();
  if (!o.quiet && lead)
    std::fprintf(stderr, "hrssm train: %s at %lld frames, %lld gradient steps%s\n",
                 code == 0 ? "done" : "stopped", static_cast<long long>(driver.frames()),
                 static_cast<long long>(driver.counters().gradient_steps), driver.resumed() ? " (resumed)" : "");
  return code;
}

CommandRegistration reg(
    "train", "Train an agent (HRSSM, its ablations or DreamerV3) from pixels; rerunning on a logdir resumes it",
    [](CLI::App& sub) {
      auto o = std::make_shared<TrainOptions>();
      add_run_flags(sub, o->flags);
      sub.add_option("--preset", o->presets,
                     "Config presets applied over `defaults`, left to right (paper, small, debug, maniskill, maniskill_small); repeatable")
          ->take_all();
      sub.add_option("--logdir", o->logdir, "Run directory (default runs/<task>-<agent>-<seed>) [config logdir]");
      sub.add_option("--set", o->sets, "Config override key=value (repeatable; unknown keys are errors)");
      sub.add_flag("--override-config", o->override_config,
                   "On resume, apply command-line values that differ from the run's config.yaml instead of refusing");
      sub.add_flag("--allow-replay-reset", o->allow_replay_reset,
                   "On resume, if the saved replay cannot be loaded (corrupt or missing), continue from the "
                   "checkpoint with an empty replay instead of refusing");
      add_device_flags(sub, o->flags);
      add_render_flags(sub, o->flags);
      sub.add_flag("--quiet", o->quiet, "No console progress lines");
      sub.add_flag("--print-config", o->print_config,
                   "Print the config.yaml this command would train with (presets, --set, flags, or the resumed run's) "
                   "and exit 0 without creating or changing the logdir");
      // Data parallelism (README "Scaling out").
      o->flags.add(sub, "--nproc", "dist.world_size",
                   "Data-parallel ranks on this machine: launches that many processes of this program "
                   "(batch_size is the global batch, split evenly)");
      o->flags.add(sub, "--backend", "dist.backend", "Collectives: gloo, nccl or auto (nccl for CUDA devices)");
      sub.add_option("--rank", o->rank, "This process's rank of a multi-machine run (else RANK)");
      sub.add_option("--world-size", o->world_size, "The number of ranks of a multi-machine run (else WORLD_SIZE)");
      sub.add_option("--master", o->master, "HOST:PORT where rank 0 hosts the rendezvous (else MASTER_ADDR, MASTER_PORT)");
      add_distraction_flags(sub, o->flags);
      return [o] { return run(*o); };
    });

}  // namespace
}  // namespace hrssm::cli
