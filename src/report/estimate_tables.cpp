#include "report/estimate_tables.h"

#include <stdexcept>

#include <fmt/format.h>

#include "report/tables.h"
#include "report/text_table.h"

namespace hrssm::report {
namespace {

using Escape = std::string (*)(const std::string&);

bool same_settings(const BootstrapSettings& a, const BootstrapSettings& b) {
  return a.resamples == b.resamples && a.seed == b.seed && a.confidence == b.confidence;
}

// The settings every estimate shares, after checking that all rows match the first.
BootstrapSettings check_rows(const std::vector<AgentEstimates>& rows) {
  if (rows.empty() || rows.front().estimates.empty()) {
    throw std::invalid_argument("an estimates table needs at least one row and one aggregate");
  }
  const auto& first = rows.front().estimates;
  for (const auto& row : rows) {
    if (row.estimates.size() != first.size()) {
      throw std::invalid_argument(row.agent + " has a different number of aggregates");
    }
    for (std::size_t i = 0; i < first.size(); ++i) {
      if (row.estimates[i].name != first[i].name ||
          !same_settings(row.estimates[i].estimate.bootstrap, first[0].estimate.bootstrap)) {
        throw std::invalid_argument(row.agent + " differs in its aggregates or their intervals");
      }
    }
  }
  return first[0].estimate.bootstrap;
}

bool any_without_interval(const std::vector<AgentEstimates>& rows) {
  for (const auto& row : rows)
    for (const auto& e : row.estimates)
      if (!e.estimate.has_interval) return true;
  return false;
}

std::string interval_note(const BootstrapSettings& s, bool without) {
  std::string note = fmt::format("{:g}% stratified bootstrap confidence intervals, {} resamples, seed {}.",
                                 s.confidence * 100.0, s.resamples, s.seed);
  if (without)
    note += fmt::format(" \"no CI\": fewer than {} runs on a task, too few for an interval.", kMinRunsForInterval);
  return note;
}

TextRows interval_rows(const std::vector<AgentEstimates>& rows, int decimals, Escape escape) {
  TextRows text{{"Agent"}};
  for (const auto& e : rows.front().estimates) text[0].push_back(escape(e.name));
  for (const auto& row : rows) {
    text.push_back({escape(row.agent)});
    for (const auto& e : row.estimates) {
      text.back().push_back(interval_text(e.estimate, decimals));
    }
  }
  return text;
}

}  // namespace

std::string interval_text(const Estimate& e, int decimals) {
  if (!e.has_interval)
    return fmt::format("{:.{}f} (no CI: {} run{})", e.point, decimals, e.fewest_runs, e.fewest_runs == 1 ? "" : "s");
  return fmt::format("{:.{}f} [{:.{}f}, {:.{}f}]", e.point, decimals, e.lower, decimals, e.upper, decimals);
}

std::string estimates_markdown(const std::vector<AgentEstimates>& rows, int decimals) {
  const BootstrapSettings settings = check_rows(rows);
  return markdown_text(interval_rows(rows, decimals, escape_markdown)) + "\n" +
         interval_note(settings, any_without_interval(rows)) + "\n";
}

std::string estimates_html(const std::vector<AgentEstimates>& rows, int decimals) {
  const BootstrapSettings settings = check_rows(rows);
  return html_text(interval_rows(rows, decimals, escape_html)) + "<p>" + interval_note(settings, any_without_interval(rows)) + "</p>\n";
}

std::string estimates_latex(const std::vector<AgentEstimates>& rows, int decimals) {
  const BootstrapSettings settings = check_rows(rows);
  return "% " + interval_note(settings, any_without_interval(rows)) + "\n" +
         latex_text(interval_rows(rows, decimals, escape_latex));
}

std::string estimates_csv(const std::vector<AgentEstimates>& rows) {
  check_rows(rows);
  TextRows text{{"Agent"}};
  for (const auto& e : rows.front().estimates) {
    text[0].insert(text[0].end(), {e.name, e.name + " lower", e.name + " upper"});
  }
  text[0].insert(text[0].end(), {"fewest runs", "confidence", "resamples", "seed"});
  for (const auto& row : rows) {
    text.push_back({row.agent});
    for (const auto& e : row.estimates) {
      const bool ci = e.estimate.has_interval;  // without one, its bounds are empty fields
      text.back().insert(text.back().end(), {shortest_number(e.estimate.point),
                                             ci ? shortest_number(e.estimate.lower) : "",
                                             ci ? shortest_number(e.estimate.upper) : ""});
    }
    const BootstrapSettings& s = row.estimates.front().estimate.bootstrap;
    text.back().insert(text.back().end(), {std::to_string(row.estimates.front().estimate.fewest_runs),
                                           shortest_number(s.confidence),
                                           std::to_string(s.resamples), std::to_string(s.seed)});
  }
  return csv_text(text);
}

}  // namespace hrssm::report
