// `hrssm sweep`: a grid of `hrssm train` runs (agents x tasks x distractions x config values x
// seeds), N at a time, one logdir per run under <out>/runs, recorded in <out>/sweep.json.
// Rerunning the same command resumes every unfinished run and skips the finished ones; a run
// that fails is reported with its log's tail and the others go on.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <map>
#include <thread>

#include "agent/agent.h"
#include "cli/command.h"
#include "common/config.h"
#include "common/error.h"
#include "distract/spec.h"
#include "env/task.h"
#include "sweep/manifest.h"
#include "sweep/scheduler.h"
#include "sweep/spec.h"

namespace hrssm::cli {
namespace {

namespace fs = std::filesystem;

struct SweepOptions {
  std::string file;
  std::string agents, tasks, seeds, distractions, source, eval_source, steps;
  std::vector<std::string> presets, sets, vary;
  int jobs = 0, threads = -1;
  std::string out;
  bool dry_run = false;
  double progress_seconds = 30.0;
};

constexpr const char* kEvalsDir = "evals";  // <logdir>/evals/<name>.json

// Runs may be resumed from another working directory: a source must not depend on it.
std::string absolute_source(const std::string& source) {
  if (source.empty() || source.rfind("procedural", 0) == 0) return source;
  return fs::absolute(source).lexically_normal().string();
}

// The sweep file's settings, then every flag given on the command line over them.
sweep::SweepSpec spec_of(const SweepOptions& o) {
  sweep::SweepSpec spec = o.file.empty() ? sweep::SweepSpec{} : sweep::spec_from_yaml_file(o.file);
  if (!o.agents.empty()) spec.agents = sweep::split_list(o.agents);
  if (!o.tasks.empty()) spec.tasks = sweep::split_list(o.tasks);
  if (!o.distractions.empty()) spec.distractions = sweep::split_list(o.distractions);
  if (!o.seeds.empty()) spec.seeds = sweep::parse_seeds(sweep::split_list(o.seeds));
  if (!o.source.empty()) spec.distraction_source = o.source;
  if (!o.eval_source.empty()) spec.eval_source = o.eval_source;
  if (!o.presets.empty()) spec.presets = o.presets;
  if (!o.steps.empty()) spec.steps = o.steps;
  spec.sets.insert(spec.sets.end(), o.sets.begin(), o.sets.end());
  for (const auto& v : o.vary) spec.vary.push_back(sweep::parse_vary(v));
  if (o.jobs > 0) spec.jobs = o.jobs;
  if (o.threads >= 0) spec.threads = o.threads;
  if (spec.jobs < 1) throw UsageError("sweep: jobs must be at least 1");
  // Runs may be resumed from another working directory: their source must not depend on it.
  for (std::string* source : {&spec.distraction_source, &spec.eval_source}) *source = absolute_source(*source);
  for (auto& e : spec.evals) {
    e.source = absolute_source(e.source);
    e.distraction = distract::parse_mode(e.distraction);
  }
  for (auto& d : spec.distractions) d = distract::parse_mode(d);
  return spec;
}

// The evaluations of a run that have no JSON yet, as `hrssm eval` command lines.
std::vector<std::vector<std::string>> missing_evals(const sweep::SweepSpec& spec, const fs::path& logdir,
                                                    const fs::path& exe, int threads) {
  std::vector<std::vector<std::string>> commands;
  for (const auto& e : spec.evals) {
    const fs::path json = logdir / kEvalsDir / (e.name + ".json");
    if (fs::exists(json)) continue;
    std::vector<std::string> argv = {exe.string()};
    for (const auto& a : sweep::eval_args(e)) argv.push_back(a);
    argv.insert(argv.end(), {"--logdir", logdir.string(), "--threads", std::to_string(threads), "--out", json.string()});
    commands.push_back(std::move(argv));
  }
  return commands;
}

// The `hrssm train` command line of a run.
std::vector<std::string> train_command(const sweep::RunRecord& r, const fs::path& out, const fs::path& exe,
                                       int threads) {
  std::vector<std::string> argv = {exe.string()};
  argv.insert(argv.end(), r.run.train_args.begin(), r.run.train_args.end());
  argv.insert(argv.end(), {"--logdir", (out / r.logdir).string(), "--threads", std::to_string(threads)});
  return argv;
}

std::string command_line(const std::vector<std::string>& argv) {
  std::string line;
  for (const auto& a : argv) line += (line.empty() ? "" : " ") + a;
  return line;
}

// Checks a run's settings the way `train` will (names, keys, values) and returns its frames.
int64_t checked_steps(const sweep::SweepSpec& spec, const sweep::PlannedRun& run) {
  std::vector<std::string> overrides = spec.sets;
  for (const auto& [key, value] : run.varied) overrides.push_back(key + "=" + value);
  if (!spec.steps.empty()) overrides.push_back("run.steps=" + spec.steps);
  Config c = Config::load(spec.presets, overrides);
  const auto agents = agent::agent_names();
  if (std::find(agents.begin(), agents.end(), run.agent) == agents.end()) {
    std::string known;
    for (const auto& a : agents) known += (known.empty() ? "" : ", ") + a;
    throw UsageError("sweep: unknown agent '" + run.agent + "'; known agents: " + known);
  }
  env::canonical_task_name(run.task);
  if (run.distraction != "none" && spec.distraction_source.empty() &&
      c.get<std::string>("distraction.source").rfind("procedural", 0) != 0)
    throw UsageError("sweep: distraction " + run.distraction + " needs --distraction-source");
  return c.get<int64_t>("run.steps");
}

fs::path self_executable() {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (ec) throw std::runtime_error("cannot find the hrssm executable (/proc/self/exe): " + ec.message());
  return exe;
}


// Merges the plan into the manifest (runs of an earlier, larger grid stay listed) and returns
// the indices of the runs to start; `planned` gets every run of this grid.
std::vector<size_t> plan_into(sweep::Manifest& m, const sweep::SweepSpec& spec, const fs::path& out,
                              std::vector<size_t>& planned) {
  std::vector<size_t> todo;
  for (const auto& run : sweep::plan_runs(spec)) {
    const int64_t steps = checked_steps(spec, run);
    sweep::RunRecord* r = m.find(run.name);
    if (!r) {
      m.runs.push_back({});
      r = &m.runs.back();
    }
    const bool same_length = r->steps == steps;
    r->run = run;
    r->logdir = (fs::path("runs") / run.name).string();
    r->steps = steps;
    r->frames = sweep::last_logged_frames(out / r->logdir);
    const bool finished = r->status == sweep::RunStatus::kDone && r->frames >= steps;
    planned.push_back(static_cast<size_t>(r - m.runs.data()));
    if (!(same_length && finished)) todo.push_back(planned.back());
  }
  return todo;
}

void print_dry_run(const sweep::Manifest& m, const sweep::SweepSpec& spec, const std::vector<size_t>& todo,
                   const std::vector<size_t>& planned, const fs::path& out, int threads) {
  for (size_t i = 0; i < m.runs.size(); ++i) {
    const auto& r = m.runs[i];
    const bool start = std::find(todo.begin(), todo.end(), i) != todo.end();
    std::printf("%-8s %s (%lld/%lld frames)\n  %s\n",
                !start ? "done" : r.frames > 0 ? "resume" : "start", r.run.name.c_str(),
                static_cast<long long>(r.frames), static_cast<long long>(r.steps),
                command_line(train_command(r, out, "hrssm", threads)).c_str());
    if (std::find(planned.begin(), planned.end(), i) == planned.end()) continue;  // not in this grid
    for (const auto& argv : missing_evals(spec, out / r.logdir, "hrssm", threads))
      std::printf("  then %s\n", command_line(argv).c_str());
  }
}

int run(const SweepOptions& o) {
  if (o.out.empty()) throw UsageError("sweep: --out DIR is required");
  const sweep::SweepSpec spec = spec_of(o);
  const fs::path out = fs::absolute(o.out).lexically_normal();
  if (fs::exists(out) && !fs::is_directory(out)) throw UsageError("sweep: --out '" + o.out + "' is not a directory");
  sweep::Manifest manifest = sweep::read_manifest(out);
  std::vector<size_t> planned;
  const std::vector<size_t> todo = plan_into(manifest, spec, out, planned);
  const int cores = std::max(1u, std::thread::hardware_concurrency());
  const int threads = spec.threads > 0 ? spec.threads : std::max(1, cores / spec.jobs);
  if (o.dry_run) {
    print_dry_run(manifest, spec, todo, planned, out, threads);
    return 0;
  }
  fs::create_directories(out / "runs");
  sweep::write_manifest(out, manifest);

  const fs::path exe = self_executable();
  std::vector<sweep::Job> jobs;
  for (size_t i : planned) {
    const auto& r = manifest.runs[i];
    const bool train = std::find(todo.begin(), todo.end(), i) != todo.end();
    sweep::Job job{r.run.name, out / r.logdir, {}, r.steps, missing_evals(spec, out / r.logdir, exe, threads)};
    if (train) {
      job.argv = train_command(r, out, exe, threads);
    } else if (!job.then.empty()) {  // trained already: only its missing evaluations
      job.argv = job.then.front();
      job.then.erase(job.then.begin());
    } else {
      continue;
    }
    if (!spec.evals.empty()) fs::create_directories(job.dir / kEvalsDir);
    jobs.push_back(std::move(job));
  }
  std::fprintf(stderr, "hrssm sweep: %zu runs in %s, %zu to run, %d at a time, %d threads each\n", manifest.runs.size(),
               out.c_str(), jobs.size(), spec.jobs, threads);
  sweep::SchedulerOptions so;
  so.jobs = spec.jobs;
  so.progress_seconds = o.progress_seconds;
  const auto on_change = [&](const sweep::JobResult& res) {
    sweep::RunRecord* r = manifest.find(res.name);
    r->status = res.status;
    r->exit_code = res.exit_code;
    r->frames = std::max(r->frames, res.frames);
    if (res.status != sweep::RunStatus::kRunning) r->seconds += res.seconds;
    sweep::write_manifest(out, manifest);
    sweep::write_run_record(out / r->logdir, *r);
  };
  const auto results = sweep::run_jobs(jobs, so, on_change);
  std::map<sweep::RunStatus, int> count;
  for (const auto& res : results) ++count[res.status];
  const int failed = count[sweep::RunStatus::kFailed];
  std::fprintf(stderr,
               "hrssm sweep: %zu runs: %d finished now, %d failed, %d stopped, %d not started, %d busy elsewhere; "
               "manifest %s\n",
               manifest.runs.size(), count[sweep::RunStatus::kDone], failed, count[sweep::RunStatus::kStopped],
               count[sweep::RunStatus::kPending], count[sweep::RunStatus::kBusy], (out / sweep::kManifestFile).c_str());
  if (count[sweep::RunStatus::kStopped] > 0 || count[sweep::RunStatus::kPending] > 0) return 130;
  return failed > 0 ? 1 : 0;
}

CommandRegistration reg(
    "sweep", "Train a grid of runs (agents x tasks x distractions x seeds x --vary values), N at a time; rerun resumes",
    [](CLI::App& sub) {
      auto o = std::make_shared<SweepOptions>();
      sub.footer(
          "Each run is `hrssm train` with its own logdir <out>/runs/<task>-<distraction>-<agent>-s<seed>[-key=value], "
          "its output in <logdir>/train.log. Rerunning the same command resumes unfinished runs and skips finished "
          "ones (a larger --steps extends them). Exit code 0 when every run finished, 1 when one failed, 130 when "
          "stopped (Ctrl-C stops the runs after their checkpoint).");
      sub.add_option("--file", o->file,
                     "Sweep file (YAML: agents, tasks, seeds, distractions, distraction_source, presets, steps, set, "
                     "vary, jobs, threads); flags override it");
      sub.add_option("--agents", o->agents, "Agents, comma-separated (hrssm, dreamerv3, ablations)");
      sub.add_option("--tasks", o->tasks, "Tasks, comma-separated");
      sub.add_option("--seeds", o->seeds, "Seeds, comma-separated (default 0)");
      sub.add_option("--distractions", o->distractions, "Training distractions, comma-separated (default none)");
      sub.add_option("--distraction-source", o->source, "Frames for the distractions that read them (made absolute)");
      sub.add_option("--eval-distraction-source", o->eval_source,
                     "The runs' evaluation frames, e.g. held-out clips (made absolute; default: the training ones)");
      sub.add_option("--preset", o->presets, "Config presets of every run (repeatable)")->take_all();
      sub.add_option("--steps", o->steps, "Env frames per run (default: the presets' run.steps)");
      sub.add_option("--set", o->sets, "Config override key=value for every run (repeatable)");
      sub.add_option("--vary", o->vary, "A grid axis key=value1,value2,... (repeatable; each value one set of runs)");
      sub.add_option("--jobs", o->jobs, "Runs at a time (default 1)")->check(CLI::PositiveNumber);
      sub.add_option("--threads", o->threads, "LibTorch threads per run (default: hardware cores / jobs)")
          ->check(CLI::NonNegativeNumber);
      sub.add_option("--out", o->out, "Sweep folder (runs, sweep.json)")->required();
      sub.add_flag("--dry-run", o->dry_run, "Print the runs and their commands; start nothing");
      sub.add_option("--progress-seconds", o->progress_seconds, "Seconds between progress lines")
          ->check(CLI::PositiveNumber)
          ->capture_default_str();
      return [o] { return run(*o); };
    });

}  // namespace
}  // namespace hrssm::cli
