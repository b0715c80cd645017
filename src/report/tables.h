// Tables of per-seed values: each cell holds the values of one row (a task, or an agent for
// wall-clock tables) and one column (an agent or setting, or a metric), one per seed.
//
//   Markdown, LaTeX: cells "mean ± std (n)" with `decimals` digits; an empty cell is "-".
//   CSV: one row per table row; per column three fields "<column> mean", "<column> std",
//        "<column> n", numbers in their shortest exact form; an empty cell has empty fields.
// std is the sample standard deviation (n - 1 in the denominator; 0 for one value).
// LaTeX: a tabular environment with \hline rules; \ & % $ # _ { } ~ ^ in names are escaped.
#pragma once

#include <string>
#include <vector>

namespace hrssm::report {

struct MeanStd {
  double mean = 0.0;
  double std_dev = 0.0;  // sample standard deviation
  int n = 0;
};

MeanStd mean_std(const std::vector<double>& values);

struct Table {
  std::string row_header = "Task";
  std::vector<std::string> rows;
  std::vector<std::string> columns;
  std::vector<std::vector<std::vector<double>>> cells;  // cells[row][column] = per-seed values
};

std::string to_markdown(const Table& table, int decimals = 1);
std::string to_csv(const Table& table);
std::string to_latex(const Table& table, int decimals = 1);
// Cells as in Markdown, names HTML-escaped.
std::string to_html(const Table& table, int decimals = 1);

std::string escape_latex(const std::string& text);

}  // namespace hrssm::report
