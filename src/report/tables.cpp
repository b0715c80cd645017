#include "report/tables.h"

#include <charconv>
#include <cmath>
#include <numeric>
#include <stdexcept>

#include <fmt/format.h>

namespace hrssm::report {
namespace {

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

std::string shortest(double value) {
  char buffer[32];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, value);
  return std::string(buffer, result.ptr);
}

std::string csv_field(const std::string& text) {
  if (text.find_first_of(",\"\n\r") == std::string::npos) return text;
  std::string quoted = "\"";
  for (char c : text) {
    if (c == '"') quoted += '"';
    quoted += c;
  }
  return quoted + "\"";
}

std::string escape_markdown(const std::string& text) {
  std::string out;
  for (char c : text) {
    if (c == '|') out += '\\';
    out += c;
  }
  return out;
}

// "mean ± std (n)", or "-" for an empty cell; `plus_minus` is the format's ± sign.
std::string summary_cell(const std::vector<double>& values, int decimals,
                         const std::string& plus_minus) {
  if (values.empty()) return "-";
  const MeanStd s = mean_std(values);
  return fmt::format("{:.{}f}{}{:.{}f} ({})", s.mean, decimals, plus_minus, s.std_dev, decimals,
                     s.n);
}

// One line of a table whose cells are joined by `separator` between `open` and `close`.
std::string join_line(const std::vector<std::string>& fields, const std::string& open,
                      const std::string& separator, const std::string& close) {
  std::string line = open;
  for (std::size_t i = 0; i < fields.size(); ++i) line += (i ? separator : "") + fields[i];
  return line + close + "\n";
}

std::vector<std::string> summary_row(const Table& table, std::size_t row, int decimals,
                                     const std::string& plus_minus) {
  std::vector<std::string> fields;
  for (const auto& values : table.cells[row]) {
    fields.push_back(summary_cell(values, decimals, plus_minus));
  }
  return fields;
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
  check_table(table);
  std::vector<std::string> header{escape_markdown(table.row_header)};
  for (const auto& column : table.columns) header.push_back(escape_markdown(column));
  std::string out = join_line(header, "| ", " | ", " |");
  out += join_line(std::vector<std::string>(header.size(), "---"), "|", "|", "|");
  for (std::size_t r = 0; r < table.rows.size(); ++r) {
    std::vector<std::string> fields{escape_markdown(table.rows[r])};
    for (auto& cell : summary_row(table, r, decimals, " ± ")) fields.push_back(cell);
    out += join_line(fields, "| ", " | ", " |");
  }
  return out;
}

std::string to_csv(const Table& table) {
  check_table(table);
  std::vector<std::string> header{csv_field(table.row_header)};
  for (const auto& column : table.columns) {
    for (const char* part : {" mean", " std", " n"}) header.push_back(csv_field(column + part));
  }
  std::string out = join_line(header, "", ",", "");
  for (std::size_t r = 0; r < table.rows.size(); ++r) {
    std::vector<std::string> fields{csv_field(table.rows[r])};
    for (const auto& values : table.cells[r]) {
      if (values.empty()) {
        fields.insert(fields.end(), 3, "");
        continue;
      }
      const MeanStd s = mean_std(values);
      fields.insert(fields.end(), {shortest(s.mean), shortest(s.std_dev), std::to_string(s.n)});
    }
    out += join_line(fields, "", ",", "");
  }
  return out;
}

std::string to_latex(const Table& table, int decimals) {
  check_table(table);
  std::vector<std::string> header{escape_latex(table.row_header)};
  for (const auto& column : table.columns) header.push_back(escape_latex(column));
  std::string out = "\\begin{tabular}{l" + std::string(table.columns.size(), 'r') + "}\n\\hline\n";
  out += join_line(header, "", " & ", " \\\\");
  out += "\\hline\n";
  for (std::size_t r = 0; r < table.rows.size(); ++r) {
    std::vector<std::string> fields{escape_latex(table.rows[r])};
    for (auto& cell : summary_row(table, r, decimals, " $\\pm$ ")) fields.push_back(cell);
    out += join_line(fields, "", " & ", " \\\\");
  }
  return out + "\\hline\n\\end{tabular}\n";
}

}  // namespace hrssm::report
