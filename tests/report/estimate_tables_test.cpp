// Tables of aggregate estimates with their intervals: exact Markdown, CSV and LaTeX.
#include "report/estimate_tables.h"

#include <gtest/gtest.h>

#include <stdexcept>

namespace hrssm::report {
namespace {

std::vector<AgentEstimates> two_agents() {
  const BootstrapSettings s{2000, 7, 0.95};
  return {{"dreamer_v3", {{"Mean", {0.5, 0.4, 0.625, s}}, {"IQM", {0.25, 0.125, 0.375, s}}}},
          {"hrssm", {{"Mean", {0.75, 0.7, 0.8, s}}, {"IQM", {1.0, 0.9, 1.0, s}}}}};
}

TEST(ReportEstimateTables, Markdown) {
  EXPECT_EQ(estimates_markdown(two_agents(), 2),
            "| Agent | Mean | IQM |\n"
            "|---|---|---|\n"
            "| dreamer_v3 | 0.50 [0.40, 0.62] | 0.25 [0.12, 0.38] |\n"
            "| hrssm | 0.75 [0.70, 0.80] | 1.00 [0.90, 1.00] |\n"
            "\n"
            "95% stratified bootstrap confidence intervals, 2000 resamples, seed 7.\n");
}

TEST(ReportEstimateTables, Csv) {
  EXPECT_EQ(estimates_csv(two_agents()),
            "Agent,Mean,Mean lower,Mean upper,IQM,IQM lower,IQM upper,fewest runs,confidence,resamples,seed\n"
            "dreamer_v3,0.5,0.4,0.625,0.25,0.125,0.375,0,0.95,2000,7\n"
            "hrssm,0.75,0.7,0.8,1,0.9,1,0,0.95,2000,7\n");
}

TEST(ReportEstimateTables, AnEstimateWithoutAnIntervalSaysWhy) {
  std::vector<AgentEstimates> rows = two_agents();
  rows[1].estimates[0].estimate = point_only(0.75, 2, {2000, 7, 0.95});
  rows[1].estimates[1].estimate = point_only(1.0, 2, {2000, 7, 0.95});
  EXPECT_EQ(interval_text(rows[1].estimates[0].estimate, 2), "0.75 (no CI: 2 runs)");
  const std::string md = estimates_markdown(rows, 2);
  EXPECT_NE(md.find("| hrssm | 0.75 (no CI: 2 runs) | 1.00 (no CI: 2 runs) |"), std::string::npos) << md;
  EXPECT_NE(md.find("\"no CI\": fewer than 3 runs on a task"), std::string::npos) << md;
  EXPECT_EQ(estimates_csv(rows).substr(estimates_csv(rows).rfind("hrssm")), "hrssm,0.75,,,1,,,2,0.95,2000,7\n");
}

TEST(ReportEstimateTables, Latex) {
  EXPECT_EQ(estimates_latex(two_agents()),
            "% 95% stratified bootstrap confidence intervals, 2000 resamples, seed 7.\n"
            "\\begin{tabular}{lrr}\n"
            "\\hline\n"
            "Agent & Mean & IQM \\\\\n"
            "\\hline\n"
            "dreamer\\_v3 & 0.500 [0.400, 0.625] & 0.250 [0.125, 0.375] \\\\\n"
            "hrssm & 0.750 [0.700, 0.800] & 1.000 [0.900, 1.000] \\\\\n"
            "\\hline\n"
            "\\end{tabular}\n");
}

TEST(ReportEstimateTables, RowsMustShareAggregatesAndIntervals) {
  auto rows = two_agents();
  rows[1].estimates[1].name = "Median";
  EXPECT_THROW(estimates_markdown(rows), std::invalid_argument);
  rows = two_agents();
  rows[1].estimates[0].estimate.bootstrap.seed = 8;
  EXPECT_THROW(estimates_csv(rows), std::invalid_argument);
  rows = two_agents();
  rows[0].estimates.pop_back();
  EXPECT_THROW(estimates_latex(rows), std::invalid_argument);
  EXPECT_THROW(estimates_markdown({}), std::invalid_argument);
}

}  // namespace
}  // namespace hrssm::report
