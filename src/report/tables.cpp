#include "report/tables.h"

#include <cmath>
#include <numeric>
#include <stdexcept>

#include <fmt/format.h>

#include "report/text_table.h"

namespace hrssm::report {
namespace {

using Escape = std::string (*)(const std::string&);

void check_table(const Table& table) {
  if (table.cells.size() != table.rows.size()) {
    throw std::invalid_argument("table has " + std::to_string(table.rows.size()) + " rows but " +
                                std::to_string(table.cells.size()) + " rows of cells");
  }
  for (const auto& row : table.cells) {
    if (row.size() != table.columns.size()) {
      throw std::invalid_argument("table row has the wrong number of cells");
    }
  }
}

// "mean ± std (n)", or "-" for an empty cell; `plus_minus` is the format's ± sign.
std::string summary_cell(const std::vector<double>& values, int decimals,
                         const std::string& plus_minus) {
  if (values.empty()) return "-";
  const MeanStd s = mean_std(values);
  return fmt::format("{:.{}f}{}{:.{}f} ({})", s.mean, decimals, plus_minus, s.std_dev, decimals,
                     s.n);
}

// The header and one row per table row of summary cells, names escaped for the format.
TextRows summary_rows(const Table& table, int decimals, const std::string& plus_minus,
                      Escape escape) {
  check_table(table);
  TextRows rows{{escape(table.row_header)}};
  for (const auto& column : table.columns) rows[0].push_back(escape(column));
  for (std::size_t r = 0; r < table.rows.size(); ++r) {
    rows.push_back({escape(table.rows[r])});
    for (const auto& values : table.cells[r]) {
      rows.back().push_back(summary_cell(values, decimals, plus_minus));
    }
  }
  return rows;
}

}  // namespace

MeanStd mean_std(const std::vector<double>& values) {
  if (values.empty()) throw std::invalid_argument("mean and std of no values");
  const double n = static_cast<double>(values.size());
  const double mean = std::accumulate(values.begin(), values.end(), 0.0) / n;
  double squares = 0.0;
  for (double v : values) squares += (v - mean) * (v - mean);
  const double std_dev = values.size() > 1 ? std::sqrt(squares / (n - 1.0)) : 0.0;
  return {mean, std_dev, static_cast<int>(values.size())};
}

std::string escape_latex(const std::string& text) {
  std::string out;
  for (char c : text) {
    switch (c) {
      case '\\': out += "\\textbackslash{}"; break;
      case '~': out += "\\textasciitilde{}"; break;
      case '^': out += "\\textasciicircum{}"; break;
      case '&': case '%': case '$': case '#': case '_': case '{': case '}':
        out += '\\';
        out += c;
        break;
      default: out += c;
    }
  }
  return out;
}

std::string to_markdown(const Table& table, int decimals) {
  return markdown_text(summary_rows(table, decimals, " ± ", escape_markdown));
}

std::string to_latex(const Table& table, int decimals) {
  return latex_text(summary_rows(table, decimals, " $\\pm$ ", escape_latex));
}

std::string to_html(const Table& table, int decimals) {
  return html_text(summary_rows(table, decimals, " ± ", escape_html));
}

std::string to_csv(const Table& table) {
  check_table(table);
  TextRows rows{{table.row_header}};
  for (const auto& column : table.columns) {
    for (const char* part : {" mean", " std", " n"}) rows[0].push_back(column + part);
  }
  for (std::size_t r = 0; r < table.rows.size(); ++r) {
    rows.push_back({table.rows[r]});
    for (const auto& values : table.cells[r]) {
      if (values.empty()) {
        rows.back().insert(rows.back().end(), 3, "");
        continue;
      }
      const MeanStd s = mean_std(values);
      rows.back().insert(rows.back().end(), {shortest_number(s.mean), shortest_number(s.std_dev),
                                             std::to_string(s.n)});
    }
  }
  return csv_text(rows);
}

}  // namespace hrssm::report
