// index.html: every figure and table of the report on one page. It links only files this
// report wrote (and the runs' eval videos, relative to the report folder).
#include <algorithm>

#include <fmt/format.h>

#include "report/report_parts.h"
#include "report/text_table.h"

namespace hrssm::report {
namespace fs = std::filesystem;

namespace {

bool wrote(const Written& w, const std::string& name) { return std::find(w.begin(), w.end(), name) != w.end(); }

// The figure `stem` as an image (its SVG, else its PNG), or nothing when it was not written.
std::string image(const Written& w, const std::string& stem, const std::string& alt) {
  for (const char* ext : {".svg", ".png"})
    if (wrote(w, stem + ext))
      return "<p><img src=\"" + escape_html(stem + ext) + "\" alt=\"" + escape_html(alt) + "\"></p>\n";
  return "";
}

std::string improvement_html(const std::vector<Improvement>& imps) {
  TextRows rows{{"X", "Y", "P(X &gt; Y)", "caution"}};
  for (const auto& i : imps)
    rows.push_back({escape_html(i.x), escape_html(i.y), interval_text(i.estimate), escape_html(i.caution)});
  return html_text(rows);
}

std::string video_links(const std::vector<RunData>& runs, const fs::path& out) {
  std::string html;
  for (const auto& r : runs) {
    const fs::path dir = r.dir / "eval_videos";
    if (!fs::is_directory(dir)) continue;
    std::vector<fs::path> videos;
    for (const auto& e : fs::directory_iterator(dir))
      if (e.path().extension() == ".mp4") videos.push_back(e.path());
    std::sort(videos.begin(), videos.end());
    for (const auto& v : videos)
      html += "<li><a href=\"" + escape_html(fs::relative(fs::absolute(v), fs::absolute(out)).string()) + "\">" +
              escape_html(r.dir.filename().string() + "/" + v.filename().string()) + "</a></li>\n";
  }
  return html.empty() ? "<p>No eval videos (run <code>hrssm eval --video</code> on a run).</p>\n"
                      : "<ul>\n" + html + "</ul>\n";
}

std::string budget_section(const ReportData& d, const BudgetScores& b, const Written& w) {
  const std::string tag = budget_tag(b.at);
  std::string h = "<h2>Scores " + escape_html(budget_words(b.at)) + "</h2>\n";
  if (const auto rows = estimate_rows(d, b); !rows.empty()) {
    h += "<h3>Aggregate scores (normalised)</h3>\n" + image(w, "aggregates_" + tag, "aggregate scores") +
         estimates_html(rows);
  }
  h += "<h3>Performance profiles</h3>\n" + image(w, "profiles_" + tag, "performance profiles");
  if (!b.improvements.empty()) {
    h += "<h3>Probability of improvement</h3>\n" + image(w, "improvement_" + tag, "probability of improvement") +
         improvement_html(b.improvements);
  }
  h += "<h3>Eval return per task (mean ± std over seeds, n)</h3>\n" + to_html(score_table(d, b));
  if (!b.skipped.empty()) {
    h += "<p>Not scored here:</p>\n<ul>\n";
    for (const auto& s : b.skipped)
      h += "<li><code>" + escape_html(s.dir.string()) + "</code>: " + escape_html(s.reason) + "</li>\n";
    h += "</ul>\n";
  }
  return h;
}

std::string file_links(const Written& w) {
  std::string h = "<p>Files:";
  for (const auto& f : w) {
    const std::string ext = fs::path(f).extension().string();
    if (ext != ".png" && ext != ".svg") h += " <a href=\"" + escape_html(f) + "\">" + escape_html(f) + "</a>";
  }
  return h + "</p>\n";
}

}  // namespace

std::string index_html(const ReportData& d, const Written& w, const std::string& generalization_html,
                       const fs::path& out) {
  const ReportOptions& o = d.options;
  std::string h =
      "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>hrssm report</title>\n<style>"
      "body{font-family:sans-serif;max-width:1100px;margin:2em auto;}table{border-collapse:collapse;margin:1em 0;}"
      "th,td{border:1px solid #ccc;padding:4px 8px;text-align:right;}th[scope=row]{text-align:left;}"
      "img{max-width:100%;}</style></head><body>\n<h1>hrssm report</h1>\n";
  const auto count = [](std::size_t n, const char* one, const char* many) {
    return std::to_string(n) + " " + (n == 1 ? one : many);
  };
  h += fmt::format("<p>{}, {}, {}. A run's score: its last eval return at or below the "
                   "budget, normalised. Intervals: {:g}% stratified bootstrap, {} resamples, seed {}; none from fewer "
                   "than {} runs on a task.</p>\n",
                   count(d.runs->size(), "run", "runs"), count(d.groups.size(), "agent/setting", "agents/settings"),
                   count(d.tasks.size(), "task", "tasks"), o.bootstrap.confidence * 100.0,
                   o.bootstrap.resamples, o.bootstrap.seed, kMinRunsForInterval);
  h += "<h2>Learning curves</h2>\n";
  h += image(w, "curves", "learning curves of every task");
  for (const auto& task : d.tasks) h += image(w, "curves_" + file_stem(task), "learning curve of " + task);
  h += "<h2>Sample efficiency</h2>\n" + image(w, "sample_efficiency", "IQM against " + x_axis_label(o.x_axis));
  for (const auto& b : d.budgets) h += budget_section(d, b, w);
  if (!generalization_html.empty()) h += "<h2>Generalisation</h2>\n" + generalization_html;
  h += "<h2>Wall-clock</h2>\n" + to_html(d.wallclock, 3) + image(w, "wallclock", "seconds per gradient step");
  if (!o.metrics.empty()) {
    h += "<h2>Metrics</h2>\n";
    for (const auto& m : o.metrics) {
      h += image(w, "metric_" + file_stem(m) + "_all", m);
      for (const auto& task : d.tasks) h += image(w, "metric_" + file_stem(m) + "_" + file_stem(task), m + " on " + task);
    }
  }
  h += "<h2>Eval videos</h2>\n" + video_links(*d.runs, out);
  h += "<h2>Runs</h2>\n<ul>\n";
  for (const auto& r : *d.runs)
    h += "<li>" + escape_html(r.label + " · " + r.task + " · " + r.distraction + " · seed " + std::to_string(r.seed)) +
         ": <code>" + escape_html(r.dir.string()) + "</code></li>\n";
  return h + "</ul>\n" + file_links(w) + "</body></html>\n";
}

}  // namespace hrssm::report
