// Kept budgets (config run.keep_checkpoints): when training passes each budget B (env frames),
// the driver writes <logdir>/checkpoints/frames-<B>.pt, a checkpoint of the networks, optimisers
// and counters without the replay (train/checkpoint.h's frame and CRC), so evaluations and
// figures at 100k / 250k / 500k frames need no second run. eval, probe, saliency and export read
// one with --checkpoint FILE or --at FRAMES.
#pragma once

#include <cstdint>
#include <set>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace hrssm::train {

// The folder of the kept checkpoints inside a logdir.
inline constexpr const char* kKeptCheckpointDir = "checkpoints";

// "frames-<frames>.pt".
std::string kept_checkpoint_name(int64_t frames);
// <logdir>/checkpoints/frames-<frames>.pt.
std::string kept_checkpoint_path(const std::string& logdir, int64_t frames);
// The budgets of the frames-<F>.pt files in <logdir>/checkpoints, ascending (none: empty).
std::vector<int64_t> list_kept_checkpoints(const std::string& logdir);
// "checkpoints/frames-100000.pt, checkpoints/frames-250000.pt", or a sentence saying there are none.
std::string describe_kept_checkpoints(const std::string& logdir);

// Which budgets are still to be written, across resumes. The checkpoint's meta carries what was
// kept ("kept_checkpoints") and the budgets a resume found already passed without a file
// ("missed_checkpoints", reported once).
class KeptBudgets {
 public:
  // budgets: frames, any order (UsageError for a negative or fractional one; duplicates merge).
  explicit KeptBudgets(const std::vector<double>& budgets = {});

  // The budgets that `frames` has reached and that are neither kept nor missed, ascending; the
  // caller writes them and calls kept() for each.
  std::vector<int64_t> due(int64_t frames) const;
  void kept(int64_t budget) { kept_.insert(budget); }

  // On resume at `frames`: restores the meta's record and treats the files already in
  // <logdir>/checkpoints as kept (a killed run may have written one after its last checkpoint).
  // Returns the budgets below `frames` that were never kept (not reported before): the caller
  // says so once; they are recorded as missed and never written.
  std::vector<int64_t> resume(const nlohmann::json& meta, int64_t frames, const std::string& logdir);

  // The record for the checkpoint's meta.
  void to_meta(nlohmann::json& meta) const;
  const std::vector<int64_t>& budgets() const { return budgets_; }

 private:
  std::vector<int64_t> budgets_;  // ascending, unique
  std::set<int64_t> kept_, missed_;
};

}  // namespace hrssm::train
