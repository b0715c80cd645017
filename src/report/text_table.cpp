#include "report/text_table.h"

#include <charconv>
#include <cmath>
#include <stdexcept>

namespace hrssm::report {
namespace {

// One line of fields joined by `separator` between `open` and `close`.
std::string join_line(const std::vector<std::string>& fields, const std::string& open,
                      const std::string& separator, const std::string& close) {
  std::string line = open;
  for (std::size_t i = 0; i < fields.size(); ++i) line += (i ? separator : "") + fields[i];
  return line + close + "\n";
}

void check_rows(const TextRows& rows) {
  if (rows.empty()) throw std::invalid_argument("a table needs a header");
  for (const auto& row : rows) {
    if (row.size() != rows.front().size()) {
      throw std::invalid_argument("table row has the wrong number of cells");
    }
  }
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

}  // namespace

std::string markdown_text(const TextRows& rows) {
  check_rows(rows);
  std::string out = join_line(rows.front(), "| ", " | ", " |");
  out += join_line(std::vector<std::string>(rows.front().size(), "---"), "|", "|", "|");
  for (std::size_t r = 1; r < rows.size(); ++r) out += join_line(rows[r], "| ", " | ", " |");
  return out;
}

std::string csv_text(const TextRows& rows) {
  check_rows(rows);
  std::string out;
  for (const auto& row : rows) {
    std::vector<std::string> fields;
    for (const auto& field : row) fields.push_back(csv_field(field));
    out += join_line(fields, "", ",", "");
  }
  return out;
}

std::string latex_text(const TextRows& rows) {
  check_rows(rows);
  const std::size_t columns = rows.front().size();
  std::string out = "\\begin{tabular}{l" + std::string(columns - 1, 'r') + "}\n\\hline\n";
  out += join_line(rows.front(), "", " & ", " \\\\");
  out += "\\hline\n";
  for (std::size_t r = 1; r < rows.size(); ++r) out += join_line(rows[r], "", " & ", " \\\\");
  return out + "\\hline\n\\end{tabular}\n";
}

std::string escape_markdown(const std::string& text) {
  std::string out;
  for (char c : text) {
    if (c == '|') out += '\\';
    out += c;
  }
  return out;
}

std::string shortest_number(double value) {
  char buffer[32];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, value);
  return std::string(buffer, result.ptr);
}

std::string count_text(double value) {
  if (value == std::floor(value) && std::abs(value) < 1e15) return std::to_string(static_cast<long long>(value));
  return shortest_number(value);
}

std::string escape_html(const std::string& text) {
  std::string out;
  for (char c : text) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

std::string html_text(const TextRows& rows) {
  std::string out = "<table>\n";
  for (std::size_t r = 0; r < rows.size(); ++r) {
    if (r == 0) out += "<thead>";
    out += "<tr>";
    for (std::size_t c = 0; c < rows[r].size(); ++c) {
      const char* tag = r == 0 ? "th" : c == 0 ? "th scope=\"row\"" : "td";
      out += std::string("<") + tag + ">" + rows[r][c] + "</" + (r == 0 || c == 0 ? "th" : "td") + ">";
    }
    out += "</tr>";
    if (r == 0) out += "</thead>";
    out += "\n";
  }
  return out + "</table>\n";
}

}  // namespace hrssm::report
