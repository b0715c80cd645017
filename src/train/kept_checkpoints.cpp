#include "train/kept_checkpoints.h"

#include <algorithm>
#include <filesystem>
#include <regex>

#include "common/error.h"
#include "common/frames.h"

namespace hrssm::train {
namespace {

namespace fs = std::filesystem;

std::set<int64_t> json_budgets(const nlohmann::json& meta, const char* key) {
  std::set<int64_t> out;
  if (!meta.contains(key)) return out;
  for (const auto& b : meta.at(key)) out.insert(b.get<int64_t>());
  return out;
}

}  // namespace

std::string kept_checkpoint_name(int64_t frames) { return "frames-" + std::to_string(frames) + ".pt"; }

std::string kept_checkpoint_path(const std::string& logdir, int64_t frames) {
  return (fs::path(logdir) / kKeptCheckpointDir / kept_checkpoint_name(frames)).string();
}

std::vector<int64_t> list_kept_checkpoints(const std::string& logdir) {
  std::vector<int64_t> out;
  const fs::path dir = fs::path(logdir) / kKeptCheckpointDir;
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return out;
  static const std::regex name("frames-([0-9]{1,15})\\.pt");
  std::smatch m;
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    const std::string file = entry.path().filename().string();
    if (entry.is_regular_file(ec) && std::regex_match(file, m, name)) out.push_back(std::stoll(m[1].str()));
  }
  std::sort(out.begin(), out.end());
  return out;
}

std::string describe_kept_checkpoints(const std::string& logdir) {
  const std::vector<int64_t> kept = list_kept_checkpoints(logdir);
  if (kept.empty()) return "the run keeps no checkpoints in " + (fs::path(logdir) / kKeptCheckpointDir).string() +
                           " (config run.keep_checkpoints lists the frames at which training writes them)";
  std::string list;
  for (int64_t f : kept) list += (list.empty() ? "" : ", ") + std::string(kKeptCheckpointDir) + "/" + kept_checkpoint_name(f);
  return "the run keeps " + list;
}

KeptBudgets::KeptBudgets(const std::vector<double>& budgets) {
  for (double b : budgets) budgets_.push_back(whole_frames(b, std::to_string(b), "config run.keep_checkpoints entry"));
  std::sort(budgets_.begin(), budgets_.end());
  budgets_.erase(std::unique(budgets_.begin(), budgets_.end()), budgets_.end());
}

std::vector<int64_t> KeptBudgets::due(int64_t frames) const {
  std::vector<int64_t> out;
  for (int64_t b : budgets_) {
    if (b > frames) break;
    if (!kept_.count(b) && !missed_.count(b)) out.push_back(b);
  }
  return out;
}

std::vector<int64_t> KeptBudgets::resume(const nlohmann::json& meta, int64_t frames, const std::string& logdir) {
  kept_ = json_budgets(meta, "kept_checkpoints");
  missed_ = json_budgets(meta, "missed_checkpoints");
  for (int64_t f : list_kept_checkpoints(logdir)) kept_.insert(f);
  std::vector<int64_t> newly_missed = due(frames);
  missed_.insert(newly_missed.begin(), newly_missed.end());
  return newly_missed;
}

void KeptBudgets::to_meta(nlohmann::json& meta) const {
  meta["kept_checkpoints"] = std::vector<int64_t>(kept_.begin(), kept_.end());
  meta["missed_checkpoints"] = std::vector<int64_t>(missed_.begin(), missed_.end());
}

}  // namespace hrssm::train
