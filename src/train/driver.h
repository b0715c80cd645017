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
#include "common/fields.h"
#include "dist/group.h"
#include "train/checkpoint.h"
#include "train/collective.h"
#include "train/every.h"
#include "train/kept_checkpoints.h"
#include "train/logger.h"
#include "train/machine_stats.h"
#include "train/step_snapshot.h"

namespace hrssm::train {

// The config's `run`, `replay` and `dist` blocks (and logdir, seed, batch_size, batch_length,
// env.action_repeat), listed once by visit(); their defaults are configs/configs.yaml's. The
// members without a key are not settings of the run.
struct DriverOptions {
  std::string logdir;
  uint64_t seed{};
  int64_t steps{};             // frames
  int envs{};                  // train envs, and as many eval envs
  int64_t action_repeat{};
  int64_t prefill{};           // policy steps over all envs
  int64_t pretrain{};          // gradient steps at the first training call
  int64_t batch_size{};
  int64_t batch_length{};
  double train_ratio{};        // replayed steps per policy step
  int64_t eval_every{};        // frames
  int eval_episodes{};
  int64_t log_every{};         // frames
  int64_t checkpoint_every{};  // frames
  // Frames at which to keep checkpoints/frames-<F>.pt (train/kept_checkpoints.h); empty = none.
  std::vector<double> keep_checkpoints;
  // The replay block; the Driver fills in the envs' image size and count and the spill folder.
  replay::ReplayOptions replay;
  bool tensorboard{};
  // TensorBoard media (train/run_media.h): an eval episode as a GIF per eval, config and hparams.
  bool tensorboard_media{};
  // Frames between the world model's videos (write_model_videos); 0 = never. Media only.
  int64_t video_pred_every{};
  // Consecutive gradient steps with a NaN or Inf loss or gradient (each skipped) after which
  // the run stops as diverged.
  int64_t max_nonfinite_steps{};
  bool progress = true;  // console progress line at every log (not a setting of the run)
  // Consent, for one resume, to continue from the checkpoint with an empty replay when the saved
  // replay cannot be loaded (corrupt, missing); random-action prefill then runs again. Without it
  // such a resume is a UsageError naming the file. Not a setting of the run.
  bool allow_replay_reset = false;

  // Data parallelism (the config's `dist` block; README "Scaling out"). With world_size N each
  // rank owns its envs, replay shard and seed streams and samples batch_size / N sequences;
  // run.steps, run.prefill and every frame schedule count the frames of ALL ranks together.
  int world_size{};
  std::string backend;
  int64_t bucket_mb{};              // gradient all-reduce bucket size in MiB
  double timeout_seconds{};         // dist.timeout
  double connect_timeout_seconds{};  // dist.connect_timeout
  int rank = 0;  // this process's rank (not a setting: where the process runs)
  // `hrssm debug run-state`: one rank's checkpoint state and replay shard of a multi-rank run,
  // loaded without its process group. Such a Driver only loads; it must not train.
  bool inspect_only = false;

  DriverOptions();  // configs.yaml's defaults
  // UsageError for values out of range. logdir: the config's (must not be empty).
  static DriverOptions from_config(const Config& config);
  // Policy steps between gradient steps: batch_size * batch_length / train_ratio.
  // Per rank: (batch_size / world_size) * batch_length / train_ratio, so that the replay ratio of
  // the whole group (and of each rank) is train_ratio.
  double train_every() const { return static_cast<double>(rank_batch() * batch_length) / train_ratio; }
  // The sequences each rank samples per gradient step.
  int64_t rank_batch() const { return batch_size / world_size; }
  int64_t bucket_bytes() const { return bucket_mb << 20; }
};

// The (key, field) pairs of DriverOptions (common/fields.h). A frame count is read as a number
// ("1e6") and cut to whole frames; a negative one is a UsageError.
void visit(fields::Visitor& v, DriverOptions& o);

// Counters that a checkpoint carries (besides models and RNG states).
struct DriverCounters {
  int64_t policy_steps = 0;    // summed over this rank's train envs (every rank has as many)
  int64_t gradient_steps = 0;
  int64_t train_episodes = 0;  // this rank's
  int64_t evaluations = 0;
  int64_t checkpoints = 0;
  int64_t resumes = 0;
  bool pretrained = false;
  int64_t nonfinite_steps = 0;  // gradient steps skipped for a NaN or Inf loss or gradient
};

// Exit code of a run that stopped because training diverged (see Driver::run).
inline constexpr int kDivergedExitCode = 3;

// The seed of rank `rank`'s streams (envs, replay sampling, masks, torch's generator): the run
// seed itself for rank 0, so a one-rank run is the single-process run; a fork of it otherwise.
uint64_t rank_seed(uint64_t seed, int rank);

// The modules and optimisers a checkpoint of `agent` holds (driver_checkpoint.cpp).
CheckpointParts checkpoint_parts(agent::Agent& agent);

class Collector;  // train/collector.h

struct TrainingDiverged : std::runtime_error {
  using std::runtime_error::runtime_error;
};

class Driver {
 public:
  // The driver keeps the replay; `config` is saved as <logdir>/config.yaml (by rank 0).
  // `group` (world_size > 1 only; else nullptr): the ranks' process group. The driver then makes
  // the agent average its gradients over it, broadcasts rank 0's parameters at the start and on
  // resume, and agrees with the other ranks on when to log, checkpoint and stop; rank 0 alone
  // evaluates and writes metrics, TensorBoard, config.yaml and checkpoint.pt.
  Driver(const DriverOptions& options, const Config& config, agent::Agent& agent, env::EnvPool& train_envs,
         env::EnvPool& eval_envs, dist::Group* group = nullptr);
  ~Driver();

  // Trains until options.steps frames (resuming first when the logdir has a checkpoint).
  // Returns 0 when done, 130 when stopped by request_stop() / SIGINT / SIGTERM (after saving),
  // kDivergedExitCode when training diverged: max_nonfinite_steps skipped steps in a row, or a
  // distribution that non-finite parameters broke. Then the state from before the gradient step
  // that broke the model (the last one that changed it) is restored and saved as checkpoint.pt,
  // with the replay and the other counters of now; a message names its gradient step and frames.
  // (With several ranks a broken distribution is seen by one rank alone: nothing is saved.)
  int run();

  const DriverCounters& counters() const { return counters_; }
  // The counters part of a checkpoint's meta (checkpoint.pt and the kept files; `hrssm debug
  // run-state` prints it): the DriverCounters, frames, behavior_updates, agent, grad_scalers.
  nlohmann::json counters_meta() const;
  // Env frames of all ranks together (the ranks step in lockstep).
  int64_t frames() const { return counters_.policy_steps * options_.action_repeat * options_.world_size; }
  replay::Replay& replay() { return *replay_; }
  bool resumed() const { return resumed_; }

  std::string checkpoint_path() const;  // <logdir>/checkpoint.pt
  // Where a replay slot of the earlier layout lives (read when resuming such a logdir):
  // <logdir>/replay_<slot> with one rank, <logdir>/replay/rank-<rank>/replay_<slot> with several.
  std::string replay_dir(int slot) const;
  // The replay's folder (driver_checkpoint.cpp): <logdir>/replay_store, or
  // <logdir>/replay/rank-<rank>/store with several ranks.
  std::string replay_store_dir() const;
  // A rank's own counters and RNG states for that slot (several ranks only).
  std::string rank_state_path(int slot) const;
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
  int stop_diverged(const std::string& why, bool may_save);
  // Puts back the state before the step that broke the model; returns a sentence saying what
  // the checkpoint saved next holds.
  std::string restore_last_good();
  void keep_due_checkpoints();
  void save_kept_checkpoint(int64_t budget);
  void train_loop();
  void collect_step();
  void train_if_due();
  // One step of the train envs with the collector's actions (timed, counted).
  void step_envs();
  void log_if_due(bool force);
  void evaluate_now();
  // With TensorBoard media: the open-loop prediction (a decoder) and the masked inputs (masking)
  // of the batch just trained on, as GIFs (world/video_pred.h), and what they cost.
  void write_model_videos(const world::Batch& batch);
  // The machine/ and time/ values of the row about to be written (train/machine_stats.h).
  void log_machine_stats();
  bool stop_requested() const;
  // stop_requested(), agreed by all ranks (one all-reduce) so that they leave the loop together.
  // Throws TrainingDiverged on every rank when any rank's draw saw non-finite probabilities
  // since the last call (diverged_why_), so that all of them save the last good state.
  bool stop_agreed();
  void save_checkpoint_file(const nlohmann::json& meta);

  DriverOptions options_;
  Config config_;
  agent::Agent& agent_;
  env::EnvPool& train_envs_;
  env::EnvPool& eval_envs_;
  std::unique_ptr<replay::Replay> replay_;
  std::unique_ptr<Logger> logger_;
  std::unique_ptr<ProgressLine> progress_;
  SectionTimers timers_;  // where the wall time between two rows goes
  std::unique_ptr<MachineStats> machine_;
  Rng rng_;
  DriverCounters counters_;
  Every should_train_, should_log_;
  int64_t next_eval_frames_ = 0;
  int64_t next_checkpoint_frames_ = 0;
  int64_t next_video_frames_ = 0;  // not checkpointed: a resume writes the next multiple
  KeptBudgets kept_budgets_;
  std::vector<int64_t> missed_on_resume_;  // kept budgets this resume found passed (said once)
  LastGoodState last_good_;  // copied around each gradient step (train_if_due)
  agent::PolicyState policy_state_;
  std::unique_ptr<Collector> collector_;  // the train envs into the replay
  std::vector<double> finished_returns_;  // since the last log
  std::vector<int64_t> finished_lengths_;
  int replay_slot_ = 0;                   // replay_0 / replay_1 alternate for atomic swaps
  bool resumed_ = false;
  int64_t last_log_frames_ = 0;
  std::chrono::steady_clock::time_point last_log_time_;
  std::unique_ptr<Collective> collective_;  // the other ranks; no-ops with one process
  bool stopped_ = false;  // the agreed stop of the last stop_agreed()
  std::string diverged_why_;  // a deferred sampling check's NonFiniteLogits (collect_step), until agreed
};

}  // namespace hrssm::train
