// Runs a list of jobs (child processes) N at a time, each with its output appended to a log
// file in its own directory, and reports progress: runs done / running / failed, frames and an
// ETA. A job that exits non-zero is reported with the tail of its log and does not stop the
// others. SIGINT or SIGTERM to the scheduler is passed on to the running jobs (hrssm train then
// checkpoints and exits), which it waits for.
#pragma once

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "sweep/manifest.h"

namespace hrssm::sweep {

struct Job {
  std::string name;
  std::filesystem::path dir;          // the job's directory (its logdir); created if missing
  std::vector<std::string> argv;      // argv[0] is the program to execute
  int64_t target_frames = 0;          // for the progress line
  // Run one after another once argv has exited 0 (a run's evaluations), output to the same log;
  // the job is done when the last has exited 0.
  std::vector<std::vector<std::string>> then;
};

struct SchedulerOptions {
  int jobs = 1;
  double progress_seconds = 30.0;     // a progress line at least this often (and on every change)
  double poll_seconds = 0.5;
  int tail_lines = 12;                // of a failed job's log
  std::string log_name = "train.log";
  std::FILE* out = stderr;
};

struct JobResult {
  std::string name;
  RunStatus status = RunStatus::kPending;  // running (on start), done, failed, stopped or busy
  int exit_code = 0;
  int64_t frames = 0;
  double seconds = 0.0;
};

// Calls on_change when a job starts (status running) and when it ends. A job whose directory
// holds a live train lock (another process is training it) is skipped with status busy.
// Returns every job's final result in the order given.
std::vector<JobResult> run_jobs(const std::vector<Job>& jobs, const SchedulerOptions& options,
                                const std::function<void(const JobResult&)>& on_change);

// The last `lines` lines of a text file ("" when it cannot be read).
std::string file_tail(const std::filesystem::path& path, int lines);

// "sweep: 3/8 done, 2 running, 1 failed, 2 pending | 52.1k/160.0k frames | ETA 1h05m00s" for
// `runs` jobs (the others were stopped or skipped as busy).
std::string progress_line(int done, int running, int failed, int pending, int runs, int64_t frames,
                          int64_t total_frames, double eta_seconds);

}  // namespace hrssm::sweep
