#include "report/report.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <set>

#include "common/error.h"
#include "report/estimate_tables.h"
#include "report/tables.h"
#include "report/text_table.h"

namespace hrssm::report {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// The runs of one label under one training distraction: what the tables and curves compare.
struct Group {
  std::string label, distraction;
  std::string name;  // "label", or "label (distraction)" when the runs have several distractions
  std::vector<const RunData*> runs;
  std::map<std::string, std::vector<double>> raw_scores;  // per task, one per scored run
  std::vector<NamedEstimate> estimates;
  int scored = 0;
};

struct Skipped {
  fs::path dir;
  std::string reason;
};

std::string file_stem(std::string text) {
  for (char& c : text)
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '-' && c != '_' && c != '.') c = '_';
  return text;
}

void write_text(const fs::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::trunc);
  out << text;
  if (!out) throw std::runtime_error("cannot write " + path.string());
}

std::vector<Group> make_groups(const std::vector<RunData>& runs) {
  std::set<std::string> distractions;
  for (const auto& r : runs) distractions.insert(r.distraction);
  std::map<std::pair<std::string, std::string>, Group> by_key;
  std::vector<std::pair<std::string, std::string>> order;
  for (const auto& r : runs) {
    const auto key = std::make_pair(r.label, r.distraction);
    auto [it, inserted] = by_key.try_emplace(key);
    if (inserted) {
      order.push_back(key);
      it->second.label = r.label;
      it->second.distraction = r.distraction;
      it->second.name = distractions.size() > 1 ? r.label + " (" + r.distraction + ")" : r.label;
    }
    it->second.runs.push_back(&r);
  }
  std::vector<Group> groups;
  for (const auto& key : order) groups.push_back(std::move(by_key[key]));
  return groups;
}

void score_groups(std::vector<Group>& groups, const ReportOptions& o, std::vector<Skipped>& skipped) {
  for (auto& g : groups) {
    ScoreMatrix normalised;
    for (const RunData* r : g.runs) {
      // A run that has not reached the budget would be scored earlier in training than the others.
      if (o.at && !r->evals().empty() && r->evals().back().frames < *o.at) {
        skipped.push_back({r->dir, "its last eval is at " + shortest_number(r->evals().back().frames) +
                                       " frames, before the budget"});
        continue;
      }
      try {
        const double score = score_at_budget(r->evals(), o.at);
        g.raw_scores[r->task].push_back(score);
        ++g.scored;
      } catch (const std::exception&) {
        skipped.push_back({r->dir, o.at ? "no eval at or below " + shortest_number(*o.at) + " frames" : "no eval yet"});
      }
    }
    for (const auto& [task, scores] : g.raw_scores) {
      normalised.emplace_back();
      for (double s : scores) normalised.back().push_back(o.normalisation.normalise(task, s));
    }
    if (!normalised.empty()) g.estimates = aggregate_estimates(normalised, o.bootstrap);
  }
}

std::vector<std::string> all_tasks(const std::vector<RunData>& runs) {
  std::set<std::string> tasks;
  for (const auto& r : runs) tasks.insert(r.task);
  return {tasks.begin(), tasks.end()};
}

std::string json_key(const std::string& estimate_name) {
  if (estimate_name == "Mean") return "mean";
  if (estimate_name == "Median") return "median";
  if (estimate_name == "IQM") return "iqm";
  if (estimate_name == "Optimality gap") return "optimality_gap";
  return file_stem(estimate_name);
}

// Probability that a run of `x` beats a run of the baseline, over the tasks both have.
struct Improvement {
  std::string x, y;
  std::vector<std::string> tasks;
  Estimate estimate;
};

std::vector<Improvement> improvements(const std::vector<Group>& groups, const std::string& baseline,
                                      const BootstrapSettings& bootstrap) {
  std::vector<Improvement> out;
  for (const auto& base : groups) {
    if (base.label != baseline) continue;
    for (const auto& g : groups) {
      if (g.label == baseline || g.distraction != base.distraction) continue;
      Improvement imp{g.name, base.name, {}, {}};
      ScoreMatrix x, y;
      for (const auto& [task, scores] : g.raw_scores) {
        auto it = base.raw_scores.find(task);
        if (it == base.raw_scores.end()) continue;
        imp.tasks.push_back(task);
        x.push_back(scores);  // P(X > Y) is invariant to the (shared, monotone) normalisation
        y.push_back(it->second);
      }
      if (x.empty()) continue;
      imp.estimate = stratified_bootstrap_ci(x, y, probability_of_improvement, bootstrap);
      out.push_back(std::move(imp));
    }
  }
  return out;
}

Table score_table(const std::vector<Group>& groups, const std::vector<std::string>& tasks) {
  Table t;
  t.rows = tasks;
  for (const auto& g : groups) t.columns.push_back(g.name);
  for (const auto& task : tasks) {
    t.cells.emplace_back();
    for (const auto& g : groups) {
      auto it = g.raw_scores.find(task);
      t.cells.back().push_back(it == g.raw_scores.end() ? std::vector<double>{} : it->second);
    }
  }
  return t;
}

// Seconds per gradient step and env frames per second, one value per run that logged them.
Table wallclock_table(const std::vector<Group>& groups) {
  Table t;
  t.row_header = "Agent";
  t.columns = {"seconds per gradient step", "env frames per second"};
  for (const auto& g : groups) {
    t.rows.push_back(g.name);
    std::vector<double> step, fps;
    for (const RunData* r : g.runs) {
      if (const double s = r->mean_of("train_step_seconds"); std::isfinite(s)) step.push_back(s);
      if (const double f = r->mean_of("fps"); std::isfinite(f)) fps.push_back(f);
    }
    t.cells.push_back({step, fps});
  }
  return t;
}

std::vector<AgentEstimates> estimate_rows(const std::vector<Group>& groups) {
  std::vector<AgentEstimates> rows;
  for (const auto& g : groups)
    if (!g.estimates.empty()) rows.push_back({g.name, g.estimates});
  return rows;
}

// One plot per task of `metric` against env frames, a band per group; returns the file stems.
std::vector<std::string> write_curves(const std::vector<Group>& groups, const std::vector<std::string>& tasks,
                                      const std::string& metric, const std::string& prefix, const ReportOptions& o,
                                      const fs::path& out) {
  std::vector<std::string> stems;
  for (const auto& task : tasks) {
    LinePlot plot;
    std::string metric_words = metric;
    std::replace(metric_words.begin(), metric_words.end(), '_', ' ');
    plot.title = task + ": " + metric_words;
    plot.x_label = "env frames";
    plot.y_label = metric_words;
    std::vector<std::vector<EvalRun>> per_group;
    std::vector<EvalRun> every;
    for (const auto& g : groups) {
      per_group.emplace_back();
      for (const RunData* r : g.runs) {
        auto it = r->series.find(metric);
        if (r->task != task || it == r->series.end()) continue;
        EvalRun points = it->second;  // up to the budget, when there is one: what the scores compare
        if (o.at)
          points.erase(std::remove_if(points.begin(), points.end(), [&](const EvalPoint& p) { return p.frames > *o.at; }),
                       points.end());
        if (points.empty()) continue;
        per_group.back().push_back(points);
        every.push_back(std::move(points));
      }
    }
    if (every.empty()) continue;
    const std::vector<double> grid = frame_grid(every, o.curve_points);
    for (size_t i = 0; i < groups.size(); ++i) {
      if (per_group[i].empty()) continue;
      const CurveBand band = mean_curve(per_group[i], grid, o.bootstrap);
      const size_t n = per_group[i].size();
      plot.series.push_back({groups[i].name + " (" + std::to_string(n) + (n == 1 ? " run)" : " runs)"), band.frames,
                             band.mean, band.lower, band.upper});
    }
    const std::string stem = prefix + file_stem(task);
    write_plot(plot, out / (stem + ".png"), o.plot_size);
    write_plot(plot, out / (stem + ".svg"), o.plot_size);
    stems.push_back(stem);
  }
  return stems;
}

json estimate_json(const Estimate& e) { return {e.lower, e.upper}; }

json summary_json(const std::vector<Group>& groups, const std::vector<Improvement>& imps,
                  const std::vector<Skipped>& skipped, const Table& wallclock, const ReportOptions& o) {
  json j;
  j["at_frames"] = o.at ? json(*o.at) : json(nullptr);
  j["bootstrap"] = {{"resamples", o.bootstrap.resamples}, {"seed", o.bootstrap.seed},
                    {"confidence", o.bootstrap.confidence}, {"method", "stratified (runs resampled within each task)"}};
  j["normalisation"] = {{"low", o.normalisation.default_range.low}, {"high", o.normalisation.default_range.high}};
  json agents = json::object(), tasks = json::object();
  for (size_t gi = 0; gi < groups.size(); ++gi) {
    const Group& g = groups[gi];
    json a = {{"label", g.label}, {"distraction", g.distraction}, {"runs", g.scored}};
    for (const auto& e : g.estimates) {
      a[json_key(e.name)] = e.estimate.point;
      a[json_key(e.name) + "_ci"] = estimate_json(e.estimate);
    }
    json per_task = json::object();
    for (const auto& [task, scores] : g.raw_scores) {
      const MeanStd s = mean_std(scores);
      per_task[task] = {{"mean", s.mean}, {"std", s.std_dev}, {"n", s.n}};
      tasks[task][g.name] = per_task[task];
    }
    a["tasks"] = per_task;
    const auto& wc = wallclock.cells[gi];
    if (!wc[0].empty()) a["seconds_per_gradient_step"] = mean_std(wc[0]).mean;
    if (!wc[1].empty()) a["env_fps"] = mean_std(wc[1]).mean;
    agents[g.name] = a;
  }
  j["agents"] = agents;
  j["tasks"] = tasks;
  json poi = json::array();
  for (const auto& imp : imps)
    poi.push_back({{"x", imp.x}, {"y", imp.y}, {"tasks", imp.tasks}, {"probability", imp.estimate.point},
                   {"probability_ci", estimate_json(imp.estimate)}});
  j["probability_of_improvement"] = poi;
  json sk = json::array();
  for (const auto& s : skipped) sk.push_back({{"run", s.dir.string()}, {"reason", s.reason}});
  j["skipped"] = sk;
  return j;
}

std::string improvement_markdown(const std::vector<Improvement>& imps) {
  TextRows rows{{"X", "Y", "P(X > Y)", "tasks"}};
  for (const auto& i : imps) {
    std::string tasks;
    for (const auto& t : i.tasks) tasks += (tasks.empty() ? "" : ", ") + t;
    rows.push_back({escape_markdown(i.x), escape_markdown(i.y), interval_text(i.estimate), escape_markdown(tasks)});
  }
  return markdown_text(rows);
}

std::string scope_note(const ReportOptions& o) {
  return std::string("Scores: each run's last eval return") +
         (o.at ? " at or below " + shortest_number(*o.at) + " env frames" : "") + "; aggregates of returns / " +
         shortest_number(o.normalisation.default_range.high - o.normalisation.default_range.low) + ".";
}

// Links to every eval video under the runs, relative to the report folder.
std::string video_links(const std::vector<RunData>& runs, const fs::path& out) {
  std::string html;
  for (const auto& r : runs) {
    const fs::path dir = r.dir / "eval_videos";
    if (!fs::is_directory(dir)) continue;
    std::vector<fs::path> videos;
    for (const auto& e : fs::directory_iterator(dir))
      if (e.path().extension() == ".mp4") videos.push_back(e.path());
    std::sort(videos.begin(), videos.end());
    for (const auto& v : videos) {
      const std::string rel = fs::relative(v, out).string();
      html += "<li><a href=\"" + escape_html(rel) + "\">" + escape_html(r.dir.filename().string() + "/" +
                                                                          v.filename().string()) + "</a></li>\n";
    }
  }
  return html.empty() ? "<p>No eval videos (run <code>hrssm eval --video</code> on a run).</p>\n"
                      : "<ul>\n" + html + "</ul>\n";
}

std::string index_html(const std::vector<RunData>& runs, const std::vector<std::string>& tasks,
                       const std::vector<Group>& groups, const std::vector<Improvement>& imps, const Table& scores,
                       const Table& wallclock, const std::vector<std::string>& curve_stems,
                       const std::vector<std::string>& metric_stems, const ReportOptions& o, const fs::path& out) {
  std::string h =
      "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>hrssm report</title>\n<style>"
      "body{font-family:sans-serif;max-width:1100px;margin:2em auto;}table{border-collapse:collapse;margin:1em 0;}"
      "th,td{border:1px solid #ccc;padding:4px 8px;text-align:right;}th[scope=row]{text-align:left;}"
      "img{max-width:100%;}</style></head><body>\n<h1>hrssm report</h1>\n";
  h += "<p>" + std::to_string(runs.size()) + " runs, " + std::to_string(groups.size()) + " agents/settings, " +
       std::to_string(tasks.size()) + " tasks. " + escape_html(scope_note(o)) + "</p>\n";
  h += "<h2>Learning curves</h2>\n";
  for (const auto& stem : curve_stems) h += "<img src=\"" + stem + ".svg\" alt=\"" + stem + "\">\n";
  if (const auto rows = estimate_rows(groups); !rows.empty()) {
    h += "<h2>Aggregate scores</h2>\n" + estimates_html(rows);
  }
  if (!imps.empty()) {
    h += "<h2>Probability of improvement</h2>\n<table><thead><tr><th>X</th><th>Y</th><th>P(X &gt; Y)</th></tr></thead>\n";
    for (const auto& i : imps) {
      h += "<tr><th scope=\"row\">" + escape_html(i.x) + "</th><td>" + escape_html(i.y) + "</td><td>" +
           interval_text(i.estimate) + "</td></tr>\n";
    }
    h += "</table>\n";
  }
  h += "<h2>Final eval return per task (mean ± std over seeds, n)</h2>\n" + to_html(scores);
  h += "<h2>Wall-clock</h2>\n" + to_html(wallclock, 3) + "<img src=\"wallclock.svg\" alt=\"wall-clock\">\n";
  if (!metric_stems.empty()) {
    h += "<h2>Metrics</h2>\n";
    for (const auto& stem : metric_stems) h += "<img src=\"" + stem + ".svg\" alt=\"" + stem + "\">\n";
  }
  h += "<h2>Eval videos</h2>\n" + video_links(runs, out);
  h += "<h2>Runs</h2>\n<ul>\n";
  for (const auto& r : runs)
    h += "<li>" + escape_html(r.label + " · " + r.task + " · " + r.distraction + " · seed " + std::to_string(r.seed)) +
         ": <code>" + escape_html(r.dir.string()) + "</code></li>\n";
  h += "</ul>\n<p>Files: <a href=\"summary.json\">summary.json</a>, <a href=\"tables.md\">tables.md</a>, "
       "<a href=\"tables.csv\">tables.csv</a>, <a href=\"tables.tex\">tables.tex</a>, "
       "<a href=\"aggregates.csv\">aggregates.csv</a>, <a href=\"wallclock.csv\">wallclock.csv</a>.</p>\n</body></html>\n";
  return h;
}

std::string resolve_baseline(const std::vector<Group>& groups, const std::string& asked) {
  const auto has = [&](const std::string& label) {
    return std::any_of(groups.begin(), groups.end(), [&](const Group& g) { return g.label == label; });
  };
  if (!asked.empty()) {
    if (!has(asked)) {
      std::string known;
      for (const auto& g : groups) known += (known.empty() ? "" : ", ") + g.label;
      throw UsageError("--baseline " + asked + " names no agent of these runs (" + known + ")");
    }
    return asked;
  }
  return has("dreamerv3") ? "dreamerv3" : "";
}

}  // namespace

ReportResult write_report(const std::vector<RunData>& runs, const ReportOptions& o, const fs::path& out) {
  std::vector<Group> groups = make_groups(runs);
  std::vector<Skipped> skipped;
  score_groups(groups, o, skipped);
  ReportResult result;
  result.groups = static_cast<int>(groups.size());
  result.skipped = static_cast<int>(skipped.size());
  for (const auto& g : groups) result.runs += g.scored;
  if (result.runs == 0)
    throw UsageError(o.at ? "no run has an eval at or below " + shortest_number(*o.at) + " frames"
                          : "no run has an eval yet");
  const std::string baseline = resolve_baseline(groups, o.baseline);
  const std::vector<Improvement> imps = improvements(groups, baseline, o.bootstrap);
  const std::vector<std::string> tasks = all_tasks(runs);
  fs::create_directories(out);

  const Table scores = score_table(groups, tasks);
  const Table wallclock = wallclock_table(groups);
  const auto rows = estimate_rows(groups);
  const std::string note = scope_note(o);
  std::string md = "# Results\n\n" + note + "\n\n## Final eval return per task (mean ± std over seeds, n)\n\n" +
                   to_markdown(scores) + "\n## Aggregate scores\n\n" + estimates_markdown(rows);
  if (!imps.empty()) md += "\n## Probability of improvement\n\n" + improvement_markdown(imps);
  md += "\n## Wall-clock\n\n" + to_markdown(wallclock, 3);
  write_text(out / "tables.md", md);
  write_text(out / "tables.csv", to_csv(scores));
  write_text(out / "tables.tex", "% " + note + "\n" + to_latex(scores) + "\n" + estimates_latex(rows));
  write_text(out / "aggregates.csv", estimates_csv(rows));
  write_text(out / "wallclock.csv", to_csv(wallclock));
  result.files = {"tables.md", "tables.csv", "tables.tex", "aggregates.csv", "wallclock.csv"};

  BarChart bars;
  bars.title = "Seconds per gradient step (mean ± std over runs)";
  bars.y_label = "seconds";
  for (size_t i = 0; i < groups.size(); ++i)
    if (!wallclock.cells[i][0].empty()) {
      const MeanStd s = mean_std(wallclock.cells[i][0]);
      bars.bars.push_back({groups[i].name, s.mean, s.std_dev});
    }
  if (!bars.bars.empty()) {
    write_plot(bars, out / "wallclock.png", o.plot_size);
    write_plot(bars, out / "wallclock.svg", o.plot_size);
    result.files.insert(result.files.end(), {"wallclock.png", "wallclock.svg"});
  }
  const auto curve_stems = write_curves(groups, tasks, "eval_return", "curves_", o, out);
  std::vector<std::string> metric_stems;
  for (const auto& m : o.metrics)
    for (const auto& stem : write_curves(groups, tasks, m, "metric_" + file_stem(m) + "_", o, out))
      metric_stems.push_back(stem);
  std::vector<std::string> stems = curve_stems;
  stems.insert(stems.end(), metric_stems.begin(), metric_stems.end());
  for (const auto& s : stems) result.files.insert(result.files.end(), {s + ".png", s + ".svg"});

  write_text(out / "summary.json", summary_json(groups, imps, skipped, wallclock, o).dump(2) + "\n");
  write_text(out / "index.html",
             index_html(runs, tasks, groups, imps, scores, wallclock, curve_stems, metric_stems, o, out));
  result.files.insert(result.files.end(), {"summary.json", "index.html"});
  return result;
}

}  // namespace hrssm::report
