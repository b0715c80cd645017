// The sweep's record of its runs: <out>/sweep.json, rewritten (atomically) whenever a run starts
// or ends, and <logdir>/sweep-run.json in each run, which tells `hrssm report` the run's label.
//
// sweep.json: {"version": 1, "runs": [{"name", "logdir" (relative to <out>), "agent", "task",
//   "distraction", "seed", "varied": {key: value}, "label", "args": [...], "steps",
//   "status": pending|running|done|failed|stopped|busy, "exit_code", "frames", "seconds"}]}
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "sweep/spec.h"

namespace hrssm::sweep {

enum class RunStatus { kPending, kRunning, kDone, kFailed, kStopped, kBusy };
const char* status_name(RunStatus s);
RunStatus status_from_name(const std::string& name);  // unknown names read as pending

struct RunRecord {
  PlannedRun run;
  std::string logdir;       // relative to the sweep folder
  int64_t steps = 0;        // the frames the run trains for
  RunStatus status = RunStatus::kPending;
  int exit_code = 0;
  int64_t frames = 0;       // the last logged env frame count
  double seconds = 0.0;     // wall-clock of its processes under this sweep, summed over starts
};

struct Manifest {
  std::vector<RunRecord> runs;

  RunRecord* find(const std::string& name);
};

inline constexpr const char* kManifestFile = "sweep.json";

// An empty manifest when the file does not exist; UsageError naming the file when it is not a
// sweep manifest.
Manifest read_manifest(const std::filesystem::path& sweep_dir);
// Writes to a temporary name and renames it over sweep.json, so a kill never leaves half a file.
void write_manifest(const std::filesystem::path& sweep_dir, const Manifest& manifest);
void write_run_record(const std::filesystem::path& run_dir, const RunRecord& record);

// The last "step" in <run_dir>/metrics.jsonl (0 when there is none yet).
int64_t last_logged_frames(const std::filesystem::path& run_dir);

}  // namespace hrssm::sweep
