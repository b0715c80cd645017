// The training loop of docs/spec.md §8: prefill with random actions, then alternate gradient
// steps (train_ratio) and policy steps on the train envs; evaluate on separate envs every
// eval_every frames; log every log_every frames; checkpoint every checkpoint_every frames and at
// exit (also on SIGINT/SIGTERM); resume from the logdir's checkpoint.
//
// Frame counts are env frames = policy steps x action_repeat; policy steps are summed over envs.
#pragma once

#include <atomic>
#include <chrono>
#include <stdexcept>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "agent/agent.h"
#include "common/rng.h"
#include "env/env_pool.h"
#include "replay/replay.h"
#include "common/config.h"
#include "train/every.h"
#include "train/logger.h"

namespace hrssm::train {

// The config's `run` and `replay` blocks (and batch_size, batch_length, seed, logdir,
// env.action_repeat); field defaults are those of configs/configs.yaml.
struct DriverOptions {
  std::string logdir;
  uint64_t seed = config_default<int64_t>("seed");
  int64_t steps = config_default<int64_t>("run.steps");                        // frames
  int envs = config_default<int>("run.envs");                                  // train envs, and as many eval envs
  int64_t action_repeat = config_default<int64_t>("env.action_repeat");
  int64_t prefill = config_default<int64_t>("run.prefill");                    // policy steps over all envs
  int64_t pretrain = config_default<int64_t>("run.pretrain");                  // gradient steps at the first training call
  int64_t batch_size = config_default<int64_t>("batch_size");
  int64_t batch_length = config_default<int64_t>("batch_length");
  double train_ratio = config_default<double>("run.train_ratio");              // replayed steps per policy step
  int64_t eval_every = config_default<int64_t>("run.eval_every");              // frames
  int eval_episodes = config_default<int>("run.eval_episodes");
  int64_t log_every = config_default<int64_t>("run.log_every");                // frames
  int64_t checkpoint_every = config_default<int64_t>("run.checkpoint_every");  // frames
  int64_t dataset_size = config_default<int64_t>("replay.size");               // replay capacity (transitions)
  int64_t replay_chunk = config_default<int64_t>("replay.chunk");
  int64_t replay_seed = config_default<int64_t>("replay.seed");
  bool replay_on_disk = config_default<bool>("replay.on_disk");
  bool tensorboard = config_default<bool>("run.tensorboard");
  // Consecutive gradient steps with a NaN or Inf loss or gradient (each skipped) after which
  // the run stops as diverged.
  int64_t max_nonfinite_steps = config_default<int64_t>("run.max_nonfinite_steps");
  bool progress = true;             // console progress line at every log (not a setting of the run)
  // Consent, for one resume, to continue from the checkpoint with an empty replay when the saved
  // replay cannot be loaded (corrupt, missing); random-action prefill then runs again. Without it
  // such a resume is a UsageError naming the file. Not a setting of the run.
  bool allow_replay_reset = false;

  // UsageError for values out of range. logdir: the config's (must not be empty).
  static DriverOptions from_config(const Config& config);
  // Policy steps between gradient steps: batch_size * batch_length / train_ratio.
  double train_every() const { return static_cast<double>(batch_size * batch_length) / train_ratio; }
};

// Counters that a checkpoint carries (besides models and RNG states).
struct DriverCounters {
  int64_t policy_steps = 0;    // summed over train envs
  int64_t gradient_steps = 0;
  int64_t train_episodes = 0;
  int64_t evaluations = 0;
  int64_t checkpoints = 0;
  int64_t resumes = 0;
  bool pretrained = false;
  int64_t nonfinite_steps = 0;  // gradient steps skipped for a NaN or Inf loss or gradient
};

// Exit code of a run that stopped because training diverged (see Driver::run).
inline constexpr int kDivergedExitCode = 3;

struct TrainingDiverged : std::runtime_error {
  using std::runtime_error::runtime_error;
};

class Driver {
 public:
  // The driver keeps the replay; `config` is saved as <logdir>/config.yaml.
  Driver(const DriverOptions& options, const Config& config, agent::Agent& agent, env::EnvPool& train_envs,
         env::EnvPool& eval_envs);
  ~Driver();

  // Trains until options.steps frames (resuming first when the logdir has a checkpoint).
  // Returns 0 when done, 130 when stopped by request_stop() / SIGINT / SIGTERM (after saving),
  // kDivergedExitCode when training diverged: max_nonfinite_steps skipped steps in a row (the
  // state, which they left untouched, is saved) or a distribution that non-finite parameters
  // broke (nothing is saved: the last checkpoint is the last good state). A message says which.
  int run();

  const DriverCounters& counters() const { return counters_; }
  int64_t frames() const { return counters_.policy_steps * options_.action_repeat; }
  replay::Replay& replay() { return *replay_; }
  bool resumed() const { return resumed_; }

  std::string checkpoint_path() const;  // <logdir>/checkpoint.pt
  void save_checkpoint();
  // Loads the checkpoint if there is one; returns whether it did.
  bool load_checkpoint();

  // Asks every running driver to stop after its current step (async-signal-safe).
  static void request_stop();
  // Installs SIGINT/SIGTERM handlers that call request_stop().
  static void install_signal_handlers();

 private:
  void start_episodes();
  void prefill();
  int64_t prefill_until_ = 0;  // policy steps: options_.prefill, or more after a replay reset
  int64_t consecutive_nonfinite_ = 0;
  void count_nonfinite_step(const std::vector<std::string>& what);
  int stop_diverged(const std::string& why, bool save);
  void train_loop(int64_t eval_every);
  void collect_step();
  void train_if_due();
  void step_envs(const float* actions);
  void log_if_due(bool force);
  void evaluate_now();
  bool stop_requested() const;
  void save_checkpoint_file(const nlohmann::json& meta);

  DriverOptions options_;
  Config config_;
  agent::Agent& agent_;
  env::EnvPool& train_envs_;
  env::EnvPool& eval_envs_;
  std::unique_ptr<replay::Replay> replay_;
  std::unique_ptr<Logger> logger_;
  std::unique_ptr<ProgressLine> progress_;
  Rng rng_;
  DriverCounters counters_;
  Every should_train_, should_log_;
  int64_t next_eval_frames_ = 0;
  int64_t next_checkpoint_frames_ = 0;
  agent::PolicyState policy_state_;
  std::vector<float> actions_;            // reused action buffer (envs x A)
  std::vector<double> episode_return_;    // per train env
  std::vector<int64_t> episode_length_;
  std::vector<double> finished_returns_;  // since the last log
  std::vector<int64_t> finished_lengths_;
  int replay_slot_ = 0;                   // replay_0 / replay_1 alternate for atomic swaps
  bool resumed_ = false;
  int64_t last_log_frames_ = 0;
  std::chrono::steady_clock::time_point last_log_time_;
};

}  // namespace hrssm::train
