// Tables of aggregate estimates with their bootstrap intervals: one row per agent (or per pair
// of agents, for probability of improvement), one column per aggregate.
//
//   Markdown, LaTeX: cells "point [lower, upper]" with `decimals` digits ("point (no CI: n
//                    runs)" for an estimate without an interval), and a line stating the
//                    interval: "95% stratified bootstrap confidence intervals, 50000 resamples,
//                    seed 0." (below the Markdown table; a % comment above the LaTeX one), which
//                    says why when a cell has no interval.
//   CSV: per aggregate "<name>", "<name> lower", "<name> upper" in shortest exact form (the
//        bounds empty without an interval), then fewest runs, confidence, resamples and seed.
// Every row must have the same aggregates in the same order, all from the same bootstrap
// settings; std::invalid_argument otherwise.
#pragma once

#include <string>
#include <vector>

#include "report/stats.h"

namespace hrssm::report {

struct AgentEstimates {
  std::string agent;
  std::vector<NamedEstimate> estimates;
};

// "point [lower, upper]" with `decimals` digits: one cell of these tables.
std::string interval_text(const Estimate& e, int decimals = 3);

std::string estimates_markdown(const std::vector<AgentEstimates>& rows, int decimals = 3);
std::string estimates_csv(const std::vector<AgentEstimates>& rows);
std::string estimates_latex(const std::vector<AgentEstimates>& rows, int decimals = 3);
// As Markdown: the table, then the interval note in a <p>.
std::string estimates_html(const std::vector<AgentEstimates>& rows, int decimals = 3);

}  // namespace hrssm::report
