#include "report/run_data.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <tuple>

#include "common/config.h"
#include "common/error.h"
#include "common/run_dir.h"

namespace hrssm::report {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

bool is_run_dir(const fs::path& dir) {
  return fs::is_regular_file(dir / kRunConfigFile) && fs::is_regular_file(dir / kRunMetricsFile);
}

// Appends (frames, value), first dropping the points at or after `frames` (a resumed process
// logging frames again supersedes what the killed one logged).
void append_point(EvalRun& run, double frames, double value) {
  while (!run.empty() && run.back().frames >= frames) run.pop_back();
  run.push_back({frames, value});
}

RunData load_run(const fs::path& dir, const TaskName& task_name) {
  RunData r;
  r.dir = dir;
  try {
    const Config c = Config::from_yaml_file((dir / kRunConfigFile).string());
    r.agent = c.get<std::string>("agent");
    r.task = c.get<std::string>("task");
    if (task_name) r.task = task_name(r.task);
    r.seed = c.get<int64_t>("seed");
    r.distraction = c.get<std::string>("distraction.mode");
  } catch (const std::exception& e) {
    throw UsageError("cannot read " + (dir / kRunConfigFile).string() + ": " + e.what());
  }
  r.label = r.agent;
  if (fs::exists(dir / kRunSweepRecordFile)) {
    std::ifstream in(dir / kRunSweepRecordFile);
    const json j = json::parse(in, nullptr, /*allow_exceptions=*/false);
    if (j.is_object() && j.contains("label") && j["label"].is_string()) r.label = j["label"].get<std::string>();
  }
  r.series = read_metrics(dir / kRunMetricsFile);
  r.eval_summaries = read_eval_summaries(dir);
  return r;
}

}  // namespace

const EvalRun& RunData::evals() const {
  static const EvalRun kNone;
  auto it = series.find("eval_return");
  return it == series.end() ? kNone : it->second;
}

double RunData::mean_of(const std::string& metric) const {
  auto it = series.find(metric);
  if (it == series.end() || it->second.empty()) return std::numeric_limits<double>::quiet_NaN();
  double sum = 0.0;
  for (const auto& p : it->second) sum += p.value;
  return sum / static_cast<double>(it->second.size());
}

std::map<std::string, EvalRun> read_metrics(const fs::path& metrics_file) {
  std::ifstream in(metrics_file);
  if (!in) throw UsageError("cannot read " + metrics_file.string());
  std::map<std::string, EvalRun> series;
  int line_no = 0;
  for (std::string line; std::getline(in, line);) {
    ++line_no;
    if (line.empty()) continue;
    const json row = json::parse(line, nullptr, /*allow_exceptions=*/false);
    // A run killed mid-write leaves a partial last line; anything else malformed is an error.
    if (!row.is_object() || !row.contains("step") || !row["step"].is_number()) {
      if (in.peek() == std::char_traits<char>::eof()) break;
      throw UsageError(metrics_file.string() + ":" + std::to_string(line_no) + ": not a metrics row");
    }
    const double frames = row["step"].get<double>();
    for (const auto& [name, value] : row.items())
      if (name != "step" && value.is_number() && std::isfinite(value.get<double>()))
        append_point(series[name], frames, value.get<double>());
    if (row.contains("eval_return") && row.contains("gradient_steps") && row["gradient_steps"].is_number())
      append_point(series["eval_gradient_steps"], frames, row["gradient_steps"].get<double>());
  }
  return series;
}

namespace {

double number_or(const json& j, const char* key, double fallback) {
  return j.contains(key) && j[key].is_number() ? j[key].get<double>() : fallback;
}

EvalSummary read_eval_summary(const fs::path& file) {
  std::ifstream in(file);
  const json j = json::parse(in, nullptr, /*allow_exceptions=*/false);
  if (!j.is_object() || !j.contains("mean") || !j["mean"].is_number())
    throw UsageError(file.string() + " is not an `hrssm eval` result (a JSON object with a numeric \"mean\")");
  EvalSummary e;
  e.name = file.stem().string();
  e.mean = j["mean"].get<double>();
  e.std_dev = number_or(j, "std", std::numeric_limits<double>::quiet_NaN());
  e.episodes = static_cast<int>(number_or(j, "episodes", 0.0));
  e.frames = number_or(j, "frames", std::numeric_limits<double>::quiet_NaN());
  if (j.contains("distraction")) e.distraction = j["distraction"].is_string() ? j["distraction"].get<std::string>()
                                                                               : j["distraction"].dump();
  return e;
}

}  // namespace

std::vector<EvalSummary> read_eval_summaries(const fs::path& run_dir) {
  const fs::path dir = run_dir / "evals";
  std::vector<fs::path> files;
  if (fs::is_directory(dir))
    for (const auto& entry : fs::directory_iterator(dir))
      if (entry.is_regular_file() && entry.path().extension() == ".json") files.push_back(entry.path());
  std::sort(files.begin(), files.end());
  std::vector<EvalSummary> out;
  for (const auto& f : files) out.push_back(read_eval_summary(f));
  return out;
}

std::vector<RunData> load_runs(const std::vector<fs::path>& paths, const TaskName& task_name) {
  std::vector<RunData> runs;
  for (const auto& path : paths) {
    if (!fs::exists(path)) throw UsageError("no such run or sweep folder: " + path.string());
    const size_t before = runs.size();
    if (is_run_dir(path)) {
      runs.push_back(load_run(path, task_name));
    } else if (fs::is_directory(path)) {
      std::vector<fs::path> dirs;
      for (const auto& entry : fs::recursive_directory_iterator(path))
        if (entry.is_directory() && is_run_dir(entry.path())) dirs.push_back(entry.path());
      std::sort(dirs.begin(), dirs.end());
      for (const auto& d : dirs) runs.push_back(load_run(d, task_name));
    }
    if (runs.size() == before)
      throw UsageError(path.string() + " holds no run (a folder with config.yaml and metrics.jsonl)");
  }
  std::stable_sort(runs.begin(), runs.end(), [](const RunData& a, const RunData& b) {
    return std::tie(a.label, a.distraction, a.task, a.seed) < std::tie(b.label, b.distraction, b.task, b.seed);
  });
  return runs;
}

}  // namespace hrssm::report
