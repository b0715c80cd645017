// What a sweep runs: the grid of agents x tasks x distractions x seeds x config values, and the
// `hrssm train` command line of each cell.
//
// Every run gets a directory <out>/runs/<task>-<distraction>-<agent>-s<seed>[-<key>=<value>...]
// and the same command line each time the sweep is started, so that rerunning the sweep resumes
// every run by its logdir (train refuses a command line that contradicts a run's saved config).
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace hrssm::sweep {

// One grid axis over a config key (`--vary rssm.deter=256,512`).
struct VaryAxis {
  std::string key;
  std::vector<std::string> values;
};

// An evaluation of each finished run: `hrssm eval --episodes N --distraction MODE
// [--distraction-source S] [--at FRAMES] --out <logdir>/evals/<name>.json`.
struct EvalSpec {
  std::string name;         // the JSON's file name (and the report's column)
  std::string distraction;  // evaluation distraction mode
  std::string source;       // its frames; empty = the run's own evaluation source
  int episodes = 10;
  std::string at;           // a kept checkpoint's frames (run.keep_checkpoints); empty = the final one
};

struct SweepSpec {
  std::vector<std::string> agents;
  std::vector<std::string> tasks;
  std::vector<int64_t> seeds = {0};
  std::vector<std::string> distractions = {"none"};
  std::string distraction_source;   // for the modes that read frames; empty = the config's
  std::string eval_source;          // the runs' evaluation frames (unseen clips); empty = the training ones
  std::vector<std::string> presets;
  std::string steps;                // env frames per run; empty = the presets' run.steps
  std::vector<std::string> sets;    // "key=value" applied to every run
  std::vector<VaryAxis> vary;
  int jobs = 1;                     // runs at a time
  int threads = 0;                  // LibTorch threads per run; 0 = hardware cores / jobs
  std::vector<EvalSpec> evals;      // run on every finished run whose JSON is missing
};

struct PlannedRun {
  std::string name;  // its directory under <out>/runs
  std::string agent, task, distraction;
  int64_t seed = 0;
  std::vector<std::pair<std::string, std::string>> varied;  // this run's value of each axis
  std::vector<std::string> train_args;  // `hrssm train` arguments, without --logdir / --threads

  // "agent" or "agent key=value ...": what the report compares.
  std::string label() const;
};

// Every cell of the grid, in the order seeds, tasks, distractions, vary axes, agents (outermost
// first), so that the runs that finish first compare every agent on one seed, and a sweep
// stopped early can already be reported. UsageError
// for an empty axis, a duplicate value, or a `key=value` without '='.
std::vector<PlannedRun> plan_runs(const SweepSpec& spec);

// A sweep file (YAML): agents, tasks, seeds, distractions, distraction_source, eval_source,
// presets (or preset), steps, set (a mapping or a list of key=value), vary (key: [values]), jobs,
// threads, evals (a list of {name, distraction, source, episodes}). Lists may also be given as one
// comma-separated string. Every string may name environment variables as ${NAME}, so that a
// protocol names its media folders by role. UsageError for an unknown key, an unset variable or
// an eval without a name or distraction, or with a name used twice.
SweepSpec spec_from_yaml_file(const std::string& path);

// `text` with every ${NAME} replaced by the environment variable's value; UsageError naming
// `where` and the variable when it is unset or empty, or when a ${ is not closed.
std::string expand_env(const std::string& text, const std::string& where);

// `hrssm eval` arguments of one evaluation, without --logdir, --out and --threads.
std::vector<std::string> eval_args(const EvalSpec& eval);

// "a,b,c" -> {"a", "b", "c"} (empty items dropped).
std::vector<std::string> split_list(const std::string& text);
// Integer seeds; UsageError naming the first that is not one.
std::vector<int64_t> parse_seeds(const std::vector<std::string>& texts);
// "key=v1,v2" -> an axis; UsageError without '=' or values.
VaryAxis parse_vary(const std::string& text);

}  // namespace hrssm::sweep
