// File names inside a run directory (logdir) that layers below `train` read too: the sweep
// scheduler checks the lock and the metrics, the report reads metrics and config.
#pragma once

namespace hrssm {

// Held (flock) by the `hrssm train` process that owns the logdir; see common/file_lock.h.
inline constexpr const char* kRunLockFile = "train.lock";
// One JSON object per log step: {"step": env frames, name: value, ...}; eval rows carry eval_return.
inline constexpr const char* kRunMetricsFile = "metrics.jsonl";
// The run's resolved settings (Config::to_yaml).
inline constexpr const char* kRunConfigFile = "config.yaml";
// The training state `hrssm train` saves (train/checkpoint.h) and eval, export and load_policy read.
inline constexpr const char* kRunCheckpointFile = "checkpoint.pt";
// Written by `hrssm sweep` into each run it starts: the run's place in the grid and its label.
inline constexpr const char* kRunSweepRecordFile = "sweep-run.json";
// The replay's folder: chunk files and the two indexes a checkpoint alternates between (it names
// one as "replay_slot"); train/driver_checkpoint.cpp.
inline constexpr const char* kRunReplayStoreDir = "replay_store";
// The earlier layout's two replay folders, each a whole replay (read when resuming such a logdir).
inline constexpr const char* kRunReplaySlotDirs[2] = {"replay_0", "replay_1"};

}  // namespace hrssm
