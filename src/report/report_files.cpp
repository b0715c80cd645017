// The report's data files: summary.json, scores.csv, curves_<task>.csv, tables.md/.csv/.tex,
// aggregates.csv, improvement.csv, wallclock.csv and generalization.md/.csv.
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <optional>
#include <set>
#include <sstream>

#include "common/join.h"
#include "report/estimate_tables.h"
#include "report/report_parts.h"
#include "report/text_table.h"

namespace hrssm::report {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {


std::string number_or_empty(double v) { return std::isfinite(v) ? shortest_number(v) : ""; }

// `csv` with a first column `header` = `value` on every row.
std::string with_first_column(const std::string& csv, const std::string& header, const std::string& value) {
  std::istringstream in(csv);
  std::string out, line;
  for (bool first = true; std::getline(in, line); first = false) out += (first ? header : value) + "," + line + "\n";
  return out;
}

std::string improvement_markdown(const std::vector<Improvement>& imps) {
  TextRows rows{{"X", "Y", "P(X > Y)", "tasks", "caution"}};
  for (const auto& i : imps)
    rows.push_back({escape_markdown(i.x), escape_markdown(i.y), interval_text(i.estimate), escape_markdown(join(i.tasks)),
                    escape_markdown(i.caution)});
  return markdown_text(rows);
}

std::string improvement_csv(const ReportData& d) {
  TextRows rows{{"budget", "X", "Y", "P", "P lower", "P upper", "X fewest runs", "Y fewest runs", "tasks", "caution"}};
  for (const auto& b : d.budgets)
    for (const auto& i : b.improvements) {
      const bool ci = i.estimate.has_interval;
      rows.push_back({budget_tag(b.at), i.x, i.y, shortest_number(i.estimate.point),
                      ci ? shortest_number(i.estimate.lower) : "", ci ? shortest_number(i.estimate.upper) : "",
                      std::to_string(i.x_runs), std::to_string(i.y_runs), join(i.tasks), i.caution});
    }
  return csv_text(rows);
}

std::string skipped_markdown(const BudgetScores& b) {
  if (b.skipped.empty()) return "";
  std::string md = "\nNot scored here:\n\n";
  for (const auto& s : b.skipped) md += "- `" + s.dir.string() + "`: " + s.reason + "\n";
  return md;
}

std::string normalisation_note(const ScoreNormalisation& n) {
  std::string note = "normalised score = (return - " + shortest_number(n.default_range.low) + ") / " +
                     shortest_number(n.default_range.high - n.default_range.low);
  for (const auto& [task, r] : n.per_task)
    note += "; " + task + ": (return - " + shortest_number(r.low) + ") / " + shortest_number(r.high - r.low);
  return note;
}

std::string tables_markdown(const ReportData& d) {
  std::string md = "# Results\n\nScores: each run's last eval return at or below the budget; " +
                   normalisation_note(d.options.normalisation) + ".\n";
  for (const auto& b : d.budgets) {
    md += "\n## Scores " + budget_words(b.at) + "\n\n### Eval return per task (mean ± std over seeds, n)\n\n" +
          to_markdown(score_table(d, b));
    if (const auto rows = estimate_rows(d, b); !rows.empty())
      md += "\n### Aggregate scores (normalised)\n\n" + estimates_markdown(rows);
    if (!b.improvements.empty()) md += "\n### Probability of improvement\n\n" + improvement_markdown(b.improvements);
    md += skipped_markdown(b);
  }
  return md + "\n## Wall-clock\n\n" + to_markdown(d.wallclock, 3);
}

std::string tables_latex(const ReportData& d) {
  std::string tex;
  for (const auto& b : d.budgets) {
    tex += "% Eval return " + budget_words(b.at) + ", mean $\\pm$ std over seeds (n)\n" + to_latex(score_table(d, b)) + "\n";
    if (const auto rows = estimate_rows(d, b); !rows.empty()) tex += estimates_latex(rows) + "\n";
  }
  return tex;
}

std::string scores_csv(const ReportData& d) {
  TextRows rows{{"budget", "run", "group", "label", "distraction", "task", "seed", "frames", "gradient_steps", "score",
                 "raw_return"}};
  for (const auto& b : d.budgets)
    for (std::size_t g = 0; g < d.groups.size(); ++g)
      for (const auto& [task, runs] : b.groups[g].per_task)
        for (const auto& s : runs)
          rows.push_back({budget_tag(b.at), s.run->dir.string(), d.groups[g].name, d.groups[g].label,
                          d.groups[g].distraction, task, std::to_string(s.run->seed), shortest_number(s.frames),
                          number_or_empty(s.gradient_steps), shortest_number(s.score), shortest_number(s.raw)});
  return csv_text(rows);
}

std::string curves_csv(const ReportData& d, const std::string& task) {
  TextRows rows{{"run", "group", "seed", "frames", "gradient_steps", "eval_return"}};
  for (const auto& g : d.groups)
    for (const RunData* r : g.runs) {
      if (r->task != task) continue;
      const auto steps = r->series.find("eval_gradient_steps");
      for (const auto& p : r->evals()) {
        const auto s = steps == r->series.end() ? std::nullopt : value_at(steps->second, p.frames);
        rows.push_back({r->dir.string(), g.name, std::to_string(r->seed), shortest_number(p.frames),
                        s ? shortest_number(*s) : "", shortest_number(p.value)});
      }
    }
  return csv_text(rows);
}

json interval_json(const Estimate& e) { return e.has_interval ? json{e.lower, e.upper} : json(nullptr); }

json budget_json(const ReportData& d, const BudgetScores& b) {
  json j;
  j["at_frames"] = b.at ? json(*b.at) : json(nullptr);
  json agents = json::object(), tasks = json::object();
  for (std::size_t gi = 0; gi < d.groups.size(); ++gi) {
    const Group& g = d.groups[gi];
    const GroupScores& s = b.groups[gi];
    json a = {{"label", g.label}, {"distraction", g.distraction}, {"runs", s.scored}};
    for (const auto& e : s.estimates) {
      const std::string key = e.name == "Optimality gap" ? "optimality_gap" : e.name == "IQM" ? "iqm"
                              : e.name == "Mean" ? "mean" : "median";
      a[key] = e.estimate.point;
      a[key + "_ci"] = interval_json(e.estimate);
      a["fewest_runs"] = e.estimate.fewest_runs;
    }
    json per_task = json::object();
    for (const auto& [task, runs] : s.per_task) {
      const MeanStd m = mean_std(s.raw(task));
      per_task[task] = {{"mean", m.mean}, {"std", m.std_dev}, {"n", m.n}};
      tasks[task][g.name] = per_task[task];
    }
    a["tasks"] = per_task;
    const auto& wc = d.wallclock.cells[gi];
    if (!wc[0].empty()) a["seconds_per_gradient_step"] = mean_std(wc[0]).mean;
    if (!wc[1].empty()) a["env_fps"] = mean_std(wc[1]).mean;
    agents[g.name] = a;
  }
  j["agents"] = agents;
  j["tasks"] = tasks;
  json poi = json::array();
  for (const auto& i : b.improvements)
    poi.push_back({{"x", i.x}, {"y", i.y}, {"tasks", i.tasks}, {"probability", i.estimate.point},
                   {"probability_ci", interval_json(i.estimate)}, {"x_runs", i.x_runs}, {"y_runs", i.y_runs},
                   {"caution", i.caution}});
  j["probability_of_improvement"] = poi;
  json skipped = json::array();
  for (const auto& s : b.skipped) skipped.push_back({{"run", s.dir.string()}, {"reason", s.reason}});
  j["skipped"] = skipped;
  return j;
}

json summary_json(const ReportData& d) {
  const ReportOptions& o = d.options;
  json j = budget_json(d, d.budgets[d.principal]);  // the top level: the largest budget
  j["bootstrap"] = {{"resamples", o.bootstrap.resamples}, {"seed", o.bootstrap.seed},
                    {"confidence", o.bootstrap.confidence}, {"method", "stratified (runs resampled within each task)"},
                    {"min_runs_for_interval", kMinRunsForInterval}};
  json per_task = json::object();
  for (const auto& [task, r] : o.normalisation.per_task) per_task[task] = {{"low", r.low}, {"high", r.high}};
  j["normalisation"] = {{"low", o.normalisation.default_range.low}, {"high", o.normalisation.default_range.high},
                        {"per_task", per_task}};
  j["band"] = o.band == BandKind::bootstrap_ci ? "bootstrap_ci" : "standard_error";
  j["x_axis"] = o.x_axis == XAxis::frames ? "frames" : "gradient_steps";
  json budgets = json::array();
  for (const auto& b : d.budgets) budgets.push_back(budget_json(d, b));
  j["budgets"] = budgets;
  return j;
}

}  // namespace

Table score_table(const ReportData& d, const BudgetScores& b) {
  Table t;
  t.rows = d.tasks;
  for (const auto& g : d.groups) t.columns.push_back(g.name);
  for (const auto& task : d.tasks) {
    t.cells.emplace_back();
    for (const auto& g : b.groups)
      t.cells.back().push_back(g.per_task.count(task) ? g.raw(task) : std::vector<double>{});
  }
  return t;
}

std::vector<AgentEstimates> estimate_rows(const ReportData& d, const BudgetScores& b) {
  std::vector<AgentEstimates> rows;
  for (std::size_t g = 0; g < d.groups.size(); ++g)
    if (!b.groups[g].estimates.empty()) rows.push_back({d.groups[g].name, b.groups[g].estimates});
  return rows;
}

std::string budget_words(std::optional<double> at) {
  return at ? "at " + count_text(*at) + " env frames" : "at each run's last eval";
}

std::string budget_tag(std::optional<double> at) { return at ? "at" + count_text(*at) : "last"; }

std::string file_stem(std::string text) {
  for (char& c : text)
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '-' && c != '_' && c != '.') c = '_';
  return text;
}

void write_text(const fs::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::trunc | std::ios::binary);
  out << text;
  if (!out) throw std::runtime_error("cannot write " + path.string());
}

Written write_data_files(const ReportData& d, const fs::path& out) {
  Written w;
  const auto put = [&](const std::string& name, const std::string& text) {
    write_text(out / name, text);
    w.push_back(name);
  };
  put("summary.json", summary_json(d).dump(2) + "\n");
  put("scores.csv", scores_csv(d));
  for (const auto& task : d.tasks) put("curves_" + file_stem(task) + ".csv", curves_csv(d, task));
  put("tables.md", tables_markdown(d));
  std::string csv, aggregates;
  for (const auto& b : d.budgets) {
    const std::string table = with_first_column(to_csv(score_table(d, b)), "budget", budget_tag(b.at));
    csv += csv.empty() ? table : table.substr(table.find('\n') + 1);
    if (const auto rows = estimate_rows(d, b); !rows.empty()) {
      const std::string a = with_first_column(estimates_csv(rows), "budget", budget_tag(b.at));
      aggregates += aggregates.empty() ? a : a.substr(a.find('\n') + 1);
    }
  }
  put("tables.csv", csv);
  put("tables.tex", tables_latex(d));
  if (!aggregates.empty()) put("aggregates.csv", aggregates);
  put("improvement.csv", improvement_csv(d));
  put("wallclock.csv", to_csv(d.wallclock));
  return w;
}

namespace {

// What each eval setting is, as its JSONs describe its distraction (every distinct description).
std::string eval_settings_markdown(const std::vector<RunData>& runs) {
  std::map<std::string, std::set<std::string>> described;
  for (const auto& r : runs)
    for (const auto& e : r.eval_summaries) described[e.name].insert(e.distraction.empty() ? "(not given)" : e.distraction);
  std::string md = "Eval settings:\n\n";
  for (const auto& [name, texts] : described) {
    std::string all;
    for (const auto& t : texts) all += (all.empty() ? "" : "; ") + t;
    md += "- `" + name + "`: " + all + "\n";
  }
  return md;
}

}  // namespace

namespace {

// The checkpoint frames an eval was made at; nullopt where its JSON does not say.
std::optional<double> eval_frames(const EvalSummary& e) {
  return std::isnan(e.frames) ? std::nullopt : std::optional<double>(e.frames);
}

// Rows: training settings; columns: the eval settings `names`; cells: the means of the evals
// made at `frames`.
Table generalization_table(const ReportData& d, const std::set<std::string>& names, std::optional<double> frames) {
  Table t;
  t.row_header = "task: agent (training distraction)";
  t.columns.assign(names.begin(), names.end());
  for (const auto& task : d.tasks)
    for (const auto& g : d.groups) {
      std::vector<std::vector<double>> cells(t.columns.size());
      bool any = false;
      for (const RunData* r : g.runs) {
        if (r->task != task) continue;
        for (const auto& e : r->eval_summaries) {
          if (eval_frames(e) != frames) continue;
          const auto column = std::find(t.columns.begin(), t.columns.end(), e.name) - t.columns.begin();
          cells[static_cast<std::size_t>(column)].push_back(e.mean);
          any = true;
        }
      }
      if (!any) continue;
      t.rows.push_back(task + ": " + g.label + " (" + g.distraction + ")");
      t.cells.push_back(std::move(cells));
    }
  return t;
}

std::string frames_heading(std::optional<double> frames) {
  return frames ? "At " + count_text(*frames) + " env frames" : "Frames not given";
}

}  // namespace

Written write_generalization(const ReportData& d, const fs::path& out, std::string& html_table) {
  std::set<std::string> names;
  std::set<std::optional<double>> budgets;  // nullopt (frames not given) first
  for (const auto& r : *d.runs)
    for (const auto& e : r.eval_summaries) {
      names.insert(e.name);
      budgets.insert(eval_frames(e));
    }
  if (names.empty()) return {};
  std::string note =
      "Each cell: mean ± std over runs of each run's mean eval return (n runs), from the runs' "
      "evals/<setting>.json (`hrssm eval ... --out`); rows are the training setting, columns the eval setting.";
  // Evals of several checkpoints (`hrssm eval --at FRAMES` reads a kept one): a table per budget,
  // so that a cell never mixes budgets.
  if (budgets.size() > 1) note += " One table per checkpoint budget the evals were made at.";
  std::string md = "# Generalisation\n\n" + note + "\n\n", csv;
  html_table = "<p>" + escape_html(note) + "</p>\n";
  if (budgets.size() == 1) {
    const Table t = generalization_table(d, names, *budgets.begin());
    md += to_markdown(t) + "\n";
    csv = to_csv(t);
    html_table += to_html(t);
  } else {
    for (const auto& frames : budgets) {
      const Table t = generalization_table(d, names, frames);
      md += "## " + frames_heading(frames) + "\n\n" + to_markdown(t) + "\n";
      const std::string part = with_first_column(to_csv(t), "frames", frames ? count_text(*frames) : "");
      csv += csv.empty() ? part : part.substr(part.find('\n') + 1);
      html_table += "<h3>" + escape_html(frames_heading(frames)) + "</h3>\n" + to_html(t);
    }
  }
  write_text(out / "generalization.md", md + eval_settings_markdown(*d.runs));
  write_text(out / "generalization.csv", csv);
  return {"generalization.md", "generalization.csv"};
}

}  // namespace hrssm::report
