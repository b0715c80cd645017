#include "sweep/manifest.h"

#include <nlohmann/json.hpp>

#include <climits>
#include <fstream>
#include <limits>
#include <optional>
#include <sstream>

#include "common/error.h"
#include "common/json_int.h"
#include "common/run_dir.h"

namespace hrssm::sweep {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

const char* const kStatusNames[] = {"pending", "running", "done", "failed", "stopped", "busy"};

json to_json(const RunRecord& r) {
  json varied = json::object();
  for (const auto& [k, v] : r.run.varied) varied[k] = v;
  return {{"name", r.run.name},       {"logdir", r.logdir},          {"agent", r.run.agent},
          {"task", r.run.task},       {"distraction", r.run.distraction}, {"seed", r.run.seed},
          {"varied", varied},         {"label", r.run.label()},      {"args", r.run.train_args},
          {"steps", r.steps},         {"status", status_name(r.status)}, {"exit_code", r.exit_code},
          {"frames", r.frames},       {"seconds", r.seconds}};
}

// A number that is not an integer of the field's range (read_manifest names the file).
struct BadNumber {
  std::string what;
};

// j[key] (or `fallback` when absent and allowed) as an integer in [lo, hi]. nlohmann's
// get<int64_t>() casts a float unchecked: "seed": 1e300 was undefined behaviour (UBSan).
int64_t int_field(const json& j, const char* key, int64_t lo, int64_t hi, std::optional<int64_t> fallback = {}) {
  if (fallback && !j.contains(key)) return *fallback;
  const std::optional<int64_t> v = json_to_int64(j.at(key));
  if (!v || *v < lo || *v > hi) throw BadNumber{std::string("\"") + key + "\": " + j.at(key).dump() + " is not an integer here"};
  return *v;
}

RunRecord from_json(const json& j) {
  constexpr int64_t kMax = std::numeric_limits<int64_t>::max(), kMin = std::numeric_limits<int64_t>::min();
  RunRecord r;
  r.run.name = j.at("name").get<std::string>();
  r.run.agent = j.at("agent").get<std::string>();
  r.run.task = j.at("task").get<std::string>();
  r.run.distraction = j.at("distraction").get<std::string>();
  r.run.seed = int_field(j, "seed", kMin, kMax);
  for (const auto& [k, v] : j.at("varied").items()) r.run.varied.emplace_back(k, v.get<std::string>());
  r.run.train_args = j.at("args").get<std::vector<std::string>>();
  r.logdir = j.at("logdir").get<std::string>();
  r.steps = int_field(j, "steps", kMin, kMax);
  r.status = status_from_name(j.at("status").get<std::string>());
  r.exit_code = static_cast<int>(int_field(j, "exit_code", INT_MIN, INT_MAX, 0));
  r.frames = int_field(j, "frames", kMin, kMax, 0);
  r.seconds = j.value("seconds", 0.0);
  return r;
}

void write_atomically(const fs::path& path, const std::string& text) {
  const fs::path tmp = path.string() + ".tmp";
  {
    std::ofstream out(tmp, std::ios::trunc);
    out << text;
    out.flush();
    if (!out) throw std::runtime_error("cannot write " + tmp.string());
  }
  fs::rename(tmp, path);
}

}  // namespace

const char* status_name(RunStatus s) { return kStatusNames[static_cast<int>(s)]; }

RunStatus status_from_name(const std::string& name) {
  for (int i = 0; i < 6; ++i)
    if (name == kStatusNames[i]) return static_cast<RunStatus>(i);
  return RunStatus::kPending;
}

RunRecord* Manifest::find(const std::string& name) {
  for (auto& r : runs)
    if (r.run.name == name) return &r;
  return nullptr;
}

Manifest read_manifest(const fs::path& sweep_dir) {
  const fs::path path = sweep_dir / kManifestFile;
  Manifest m;
  if (!fs::exists(path)) return m;
  try {
    std::ifstream in(path);
    const json j = json::parse(in);
    if (j.value("version", 0) != 1) throw UsageError(path.string() + ": unknown sweep manifest version");
    for (const auto& r : j.at("runs")) m.runs.push_back(from_json(r));
  } catch (const json::exception& e) {
    throw UsageError(path.string() + " is not a sweep manifest (" + e.what() + ")");
  } catch (const BadNumber& e) {
    throw UsageError(path.string() + " is not a sweep manifest (" + e.what + ")");
  }
  return m;
}

void write_manifest(const fs::path& sweep_dir, const Manifest& manifest) {
  json runs = json::array();
  for (const auto& r : manifest.runs) runs.push_back(to_json(r));
  write_atomically(sweep_dir / kManifestFile, json{{"version", 1}, {"runs", runs}}.dump(1) + "\n");
}

void write_run_record(const fs::path& run_dir, const RunRecord& record) {
  write_atomically(run_dir / kRunSweepRecordFile, to_json(record).dump(1) + "\n");
}

int64_t last_logged_frames(const fs::path& run_dir) {
  std::ifstream in(run_dir / kRunMetricsFile, std::ios::binary | std::ios::ate);
  if (!in) return 0;
  // Only the tail: a metrics row is a few kB and the file grows for the whole run.
  const std::streamoff size = in.tellg();
  const std::streamoff start = std::max<std::streamoff>(0, size - 65536);
  in.seekg(start);
  std::string tail(static_cast<size_t>(size - start), '\0');
  in.read(tail.data(), static_cast<std::streamsize>(tail.size()));
  std::istringstream lines(tail);
  int64_t frames = 0;
  for (std::string line; std::getline(lines, line);) {
    const json row = json::parse(line, nullptr, /*allow_exceptions=*/false);
    // A step that is no int64 (1e300) is skipped like a torn row; get<int64_t>() would cast it
    // unchecked (undefined behaviour; found by review, confirmed under UBSan with fuzz_metrics).
    if (!row.is_object() || !row.contains("step")) continue;
    if (const std::optional<int64_t> step = json_to_int64(row["step"])) frames = *step;
  }
  return frames;
}

}  // namespace hrssm::sweep
