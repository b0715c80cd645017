// The pieces of `hrssm report` (internal to the report layer): what every writer reads, and the
// writers of its figures, data files and page.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "report/estimate_tables.h"
#include "report/report.h"
#include "report/scoring.h"
#include "report/tables.h"

namespace hrssm::report {

struct ReportData {
  const std::vector<RunData>* runs = nullptr;
  std::vector<Group> groups;
  std::vector<std::string> tasks;
  std::vector<BudgetScores> budgets;  // in the order asked
  std::size_t principal = 0;          // the budget summary.json's top level shows: the largest
  Table wallclock;
  ReportOptions options;
};

// What a writer wrote: file names relative to the report folder, in writing order.
using Written = std::vector<std::string>;

// Figures (report/figures.cpp). Each returns the files it wrote.
// Per task `<prefix><task>.png/.svg`, and their grid (`curves` or `<prefix>all`) for several tasks.
Written write_learning_curves(const ReportData& d, const std::string& metric, const std::string& prefix,
                              const std::filesystem::path& out);
Written write_sample_efficiency(const ReportData& d, const std::filesystem::path& out);
Written write_budget_figures(const ReportData& d, const BudgetScores& b, const std::filesystem::path& out);
Written write_wallclock_figure(const ReportData& d, const std::filesystem::path& out);

// Data files (report/report_files.cpp).
void write_text(const std::filesystem::path& path, const std::string& text);
std::string file_stem(std::string text);
Written write_data_files(const ReportData& d, const std::filesystem::path& out);
// generalization.md/.csv when any run holds evals/*.json; its Markdown table in `markdown`.
Written write_generalization(const ReportData& d, const std::filesystem::path& out, std::string& html_table);

// A budget's per-task table of raw scores (rows tasks, columns groups) and its aggregates.
Table score_table(const ReportData& d, const BudgetScores& b);
std::vector<AgentEstimates> estimate_rows(const ReportData& d, const BudgetScores& b);
// "at 8000 env frames" / "at each run's last eval".
std::string budget_words(std::optional<double> at);

// index.html (report/index_page.cpp): links only to `written` files and the runs' videos.
std::string index_html(const ReportData& d, const Written& written, const std::string& generalization_html,
                       const std::filesystem::path& out);

// Words for the x axis and for a learning curve's band.
std::string x_axis_label(XAxis axis);
std::string band_note(BandKind kind, double confidence, bool any_band);

}  // namespace hrssm::report
