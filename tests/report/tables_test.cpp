// Per-task tables as Markdown, CSV and LaTeX: exact output for a 2x2 example.
#include "report/tables.h"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

namespace hrssm::report {
namespace {

Table two_by_two() {
  Table t;
  t.rows = {"cheetah_run", "walker_walk"};
  t.columns = {"dreamer_v3", "hrssm & 50%"};
  t.cells = {{{1, 2, 3}, {4, 6}}, {{10}, {}}};
  return t;
}

TEST(ReportTables, MeanStdUsesTheSampleStandardDeviation) {
  const MeanStd s = mean_std({4, 6});
  EXPECT_DOUBLE_EQ(s.mean, 5.0);
  EXPECT_DOUBLE_EQ(s.std_dev, std::sqrt(2.0));
  EXPECT_EQ(s.n, 2);
  EXPECT_DOUBLE_EQ(mean_std({7}).std_dev, 0.0);
  EXPECT_THROW(mean_std({}), std::invalid_argument);
}

TEST(ReportTables, Markdown) {
  EXPECT_EQ(to_markdown(two_by_two()),
            "| Task | dreamer_v3 | hrssm & 50% |\n"
            "|---|---|---|\n"
            "| cheetah_run | 2.0 ± 1.0 (3) | 5.0 ± 1.4 (2) |\n"
            "| walker_walk | 10.0 ± 0.0 (1) | - |\n");
}

TEST(ReportTables, MarkdownWithMoreDecimalsAndAPipeInAName) {
  Table t = two_by_two();
  t.rows[1] = "a|b";
  EXPECT_EQ(to_markdown(t, 3),
            "| Task | dreamer_v3 | hrssm & 50% |\n"
            "|---|---|---|\n"
            "| cheetah_run | 2.000 ± 1.000 (3) | 5.000 ± 1.414 (2) |\n"
            "| a\\|b | 10.000 ± 0.000 (1) | - |\n");
}

TEST(ReportTables, Csv) {
  EXPECT_EQ(to_csv(two_by_two()),
            "Task,dreamer_v3 mean,dreamer_v3 std,dreamer_v3 n,"
            "hrssm & 50% mean,hrssm & 50% std,hrssm & 50% n\n"
            "cheetah_run,2,1,3,5,1.4142135623730951,2\n"
            "walker_walk,10,0,1,,,\n");
}

TEST(ReportTables, CsvQuotesFieldsWithCommasAndQuotes) {
  Table t;
  t.row_header = "Agent";
  t.rows = {"a,b"};
  t.columns = {"say \"hi\""};
  t.cells = {{{0.5}}};
  EXPECT_EQ(to_csv(t),
            "Agent,\"say \"\"hi\"\" mean\",\"say \"\"hi\"\" std\",\"say \"\"hi\"\" n\"\n"
            "\"a,b\",0.5,0,1\n");
}

TEST(ReportTables, Latex) {
  EXPECT_EQ(to_latex(two_by_two()),
            "\\begin{tabular}{lrr}\n"
            "\\hline\n"
            "Task & dreamer\\_v3 & hrssm \\& 50\\% \\\\\n"
            "\\hline\n"
            "cheetah\\_run & 2.0 $\\pm$ 1.0 (3) & 5.0 $\\pm$ 1.4 (2) \\\\\n"
            "walker\\_walk & 10.0 $\\pm$ 0.0 (1) & - \\\\\n"
            "\\hline\n"
            "\\end{tabular}\n");
}

TEST(ReportTables, LatexEscapesEverySpecialCharacter) {
  EXPECT_EQ(escape_latex("a_b%c&d$e#f{g}h~i^j\\k"),
            "a\\_b\\%c\\&d\\$e\\#f\\{g\\}h\\textasciitilde{}i\\textasciicircum{}j"
            "\\textbackslash{}k");
}

TEST(ReportTables, MismatchedCellsAreRejected) {
  Table t = two_by_two();
  t.cells[1].pop_back();
  EXPECT_THROW(to_markdown(t), std::invalid_argument);
  t.cells.pop_back();
  EXPECT_THROW(to_csv(t), std::invalid_argument);
}

}  // namespace
}  // namespace hrssm::report
