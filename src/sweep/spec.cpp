#include "sweep/spec.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cstdlib>
#include <set>

#include "common/error.h"
#include "common/frames.h"

namespace hrssm::sweep {
namespace {

void require_axis(const std::vector<std::string>& values, const char* what) {
  if (values.empty()) throw UsageError(std::string("sweep: no ") + what + " given");
  std::set<std::string> seen;
  for (const auto& v : values)
    if (!seen.insert(v).second) throw UsageError(std::string("sweep: ") + what + " lists '" + v + "' twice");
}

// A directory-name-safe form of a config value.
std::string name_part(std::string text) {
  for (char& c : text)
    if (c == '/' || c == ' ' || c == '\\') c = '_';
  return text;
}

std::vector<std::string> base_args(const SweepSpec& spec, const std::string& agent, const std::string& task,
                                   const std::string& distraction, int64_t seed) {
  std::vector<std::string> args = {"train", "--agent", agent, "--task", task, "--seed", std::to_string(seed),
                                   "--distraction", distraction};
  // The source only matters (and is only checked) for the modes that read frames; passing it to
  // `none` runs too would make their saved configs differ for nothing.
  if (distraction != "none" && !spec.distraction_source.empty())
    args.insert(args.end(), {"--distraction-source", spec.distraction_source});
  if (distraction != "none" && !spec.eval_source.empty())
    args.insert(args.end(), {"--eval-distraction-source", spec.eval_source});
  for (const auto& p : spec.presets) args.insert(args.end(), {"--preset", p});
  if (!spec.steps.empty()) args.insert(args.end(), {"--steps", spec.steps});
  for (const auto& s : spec.sets) args.insert(args.end(), {"--set", s});
  return args;
}

// Every combination of the axes' values, first axis outermost.
std::vector<std::vector<std::pair<std::string, std::string>>> vary_cells(const std::vector<VaryAxis>& axes) {
  std::vector<std::vector<std::pair<std::string, std::string>>> cells = {{}};
  for (const auto& axis : axes) {
    std::vector<std::vector<std::pair<std::string, std::string>>> next;
    for (const auto& cell : cells)
      for (const auto& v : axis.values) {
        auto c = cell;
        c.emplace_back(axis.key, v);
        next.push_back(std::move(c));
      }
    cells = std::move(next);
  }
  return cells;
}

std::vector<std::string> yaml_list(const YAML::Node& node) {
  if (node.IsScalar()) return split_list(node.as<std::string>());
  std::vector<std::string> out;
  for (const auto& item : node) out.push_back(item.as<std::string>());
  return out;
}

// The sweep file's `evals` list.
std::vector<EvalSpec> yaml_evals(const YAML::Node& node, const std::string& path) {
  if (!node.IsSequence()) throw UsageError("sweep file " + path + ": evals must be a list of {name, distraction, ...}");
  std::vector<EvalSpec> evals;
  std::set<std::string> names;
  for (const auto& item : node) {
    if (!item.IsMap()) throw UsageError("sweep file " + path + ": each of evals must be a mapping");
    EvalSpec e;
    for (const auto& kv : item) {
      const std::string key = kv.first.as<std::string>();
      const std::string where = "sweep file " + path + ": evals." + key;
      if (key == "name") e.name = expand_env(kv.second.as<std::string>(), where);
      else if (key == "distraction") e.distraction = expand_env(kv.second.as<std::string>(), where);
      else if (key == "source") e.source = expand_env(kv.second.as<std::string>(), where);
      else if (key == "episodes") e.episodes = kv.second.as<int>();
      else if (key == "at") {
        e.at = kv.second.as<std::string>();
        parse_frames(e.at, where);  // UsageError unless a whole number of frames
      }
      else throw UsageError("sweep file " + path + ": unknown eval setting '" + key +
                            "' (known: name, distraction, source, episodes, at)");
    }
    if (e.name.empty() || e.distraction.empty())
      throw UsageError("sweep file " + path + ": every eval needs a name and a distraction");
    if (e.name.find('/') != std::string::npos) throw UsageError("sweep file " + path + ": eval name '" + e.name + "' has a '/'");
    if (e.episodes < 1) throw UsageError("sweep file " + path + ": eval " + e.name + " needs at least 1 episode");
    if (!names.insert(e.name).second) throw UsageError("sweep file " + path + ": eval name '" + e.name + "' used twice");
    evals.push_back(std::move(e));
  }
  return evals;
}

}  // namespace

std::string expand_env(const std::string& text, const std::string& where) {
  std::string out;
  size_t pos = 0;
  for (size_t open; (open = text.find("${", pos)) != std::string::npos;) {
    const size_t close = text.find('}', open);
    if (close == std::string::npos) throw UsageError(where + ": '${' without '}' in '" + text + "'");
    const std::string name = text.substr(open + 2, close - open - 2);
    const char* value = std::getenv(name.c_str());
    if (value == nullptr || *value == '\0')
      throw UsageError(where + " names ${" + name + "}, which is not set: export " + name + "=... first");
    out += text.substr(pos, open - pos) + value;
    pos = close + 1;
  }
  return out + text.substr(pos);
}

std::vector<std::string> eval_args(const EvalSpec& eval) {
  std::vector<std::string> args = {"eval", "--episodes", std::to_string(eval.episodes), "--distraction",
                                   eval.distraction};
  if (!eval.source.empty()) args.insert(args.end(), {"--distraction-source", eval.source});
  if (!eval.at.empty()) args.insert(args.end(), {"--at", eval.at});
  return args;
}

std::string PlannedRun::label() const {
  std::string out = agent;
  for (const auto& [key, value] : varied) out += " " + key + "=" + value;
  return out;
}

std::vector<std::string> split_list(const std::string& text) {
  std::vector<std::string> out;
  size_t start = 0;
  while (start <= text.size()) {
    const size_t comma = std::min(text.find(',', start), text.size());
    std::string item = text.substr(start, comma - start);
    item.erase(0, item.find_first_not_of(' '));
    item.erase(item.find_last_not_of(' ') + 1);
    if (!item.empty()) out.push_back(item);
    start = comma + 1;
  }
  return out;
}

std::vector<int64_t> parse_seeds(const std::vector<std::string>& texts) {
  std::vector<int64_t> seeds;
  for (const auto& t : texts) {
    size_t used = 0;
    try {
      seeds.push_back(std::stoll(t, &used));
    } catch (const std::logic_error&) {  // not a number, or out of range
      used = 0;
    }
    if (used == 0 || used != t.size()) throw UsageError("sweep: seeds must be integers, got '" + t + "'");
  }
  return seeds;
}

VaryAxis parse_vary(const std::string& text) {
  const size_t eq = text.find('=');
  if (eq == std::string::npos || eq == 0)
    throw UsageError("sweep: --vary expects key=value1,value2,..., got '" + text + "'");
  VaryAxis axis{text.substr(0, eq), split_list(text.substr(eq + 1))};
  if (axis.values.empty()) throw UsageError("sweep: --vary " + axis.key + " has no values");
  return axis;
}

std::vector<PlannedRun> plan_runs(const SweepSpec& spec) {
  require_axis(spec.agents, "agents");
  require_axis(spec.tasks, "tasks");
  require_axis(spec.distractions, "distractions");
  std::vector<std::string> seeds;
  for (auto s : spec.seeds) seeds.push_back(std::to_string(s));
  require_axis(seeds, "seeds");
  std::set<std::string> keys;
  for (const auto& axis : spec.vary) {
    require_axis(axis.values, ("values of " + axis.key).c_str());
    if (!keys.insert(axis.key).second) throw UsageError("sweep: --vary names " + axis.key + " twice");
  }
  for (const auto& s : spec.sets)
    if (s.find('=') == std::string::npos) throw UsageError("sweep: --set expects key=value, got '" + s + "'");

  std::vector<PlannedRun> runs;
  for (int64_t seed : spec.seeds)
    for (const auto& task : spec.tasks)
      for (const auto& distraction : spec.distractions)
        for (const auto& cell : vary_cells(spec.vary))
          for (const auto& agent : spec.agents) {
            PlannedRun r;
            r.agent = agent;
            r.task = task;
            r.distraction = distraction;
            r.seed = seed;
            r.varied = cell;
            r.name = task + "-" + distraction + "-" + agent + "-s" + std::to_string(seed);
            for (const auto& [key, value] : cell) r.name += "-" + key + "=" + name_part(value);
            r.train_args = base_args(spec, agent, task, distraction, seed);
            for (const auto& [key, value] : cell) r.train_args.insert(r.train_args.end(), {"--set", key + "=" + value});
            runs.push_back(std::move(r));
          }
  return runs;
}

SweepSpec spec_from_yaml_file(const std::string& path) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::Exception& e) {
    throw UsageError("sweep file " + path + ": " + e.what());
  }
  if (!root.IsMap()) throw UsageError("sweep file " + path + ": expected a mapping of settings");
  SweepSpec spec;
  try {
    for (const auto& entry : root) {
      const std::string key = entry.first.as<std::string>();
      const YAML::Node& v = entry.second;
      const auto text = [&] { return expand_env(v.as<std::string>(), "sweep file " + path + ": " + key); };
      if (key == "agents") spec.agents = yaml_list(v);
      else if (key == "tasks") spec.tasks = yaml_list(v);
      else if (key == "distractions") spec.distractions = yaml_list(v);
      else if (key == "distraction_source") spec.distraction_source = text();
      else if (key == "eval_source") spec.eval_source = text();
      else if (key == "evals") spec.evals = yaml_evals(v, path);
      else if (key == "presets" || key == "preset") spec.presets = yaml_list(v);
      else if (key == "steps") spec.steps = v.as<std::string>();
      else if (key == "jobs") spec.jobs = v.as<int>();
      else if (key == "threads") spec.threads = v.as<int>();
      else if (key == "seeds") {
        spec.seeds = parse_seeds(yaml_list(v));
      } else if (key == "set") {
        spec.sets.clear();
        if (v.IsMap())
          for (const auto& kv : v)
            spec.sets.push_back(kv.first.as<std::string>() + "=" +
                                expand_env(kv.second.as<std::string>(), "sweep file " + path + ": set"));
        else
          spec.sets = yaml_list(v);
      } else if (key == "vary") {
        if (!v.IsMap()) throw UsageError("sweep file " + path + ": vary must map keys to lists of values");
        for (const auto& kv : v) spec.vary.push_back({kv.first.as<std::string>(), yaml_list(kv.second)});
      } else {
        throw UsageError("sweep file " + path + ": unknown setting '" + key +
                         "' (known: agents, tasks, seeds, distractions, distraction_source, eval_source, presets, "
                         "steps, set, vary, jobs, threads, evals)");
      }
    }
  } catch (const YAML::Exception& e) {
    throw UsageError("sweep file " + path + ": " + e.what());
  }
  return spec;
}

}  // namespace hrssm::sweep
