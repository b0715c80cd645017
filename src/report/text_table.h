// Rows of text laid out as a Markdown, CSV, LaTeX or HTML table (internal to the report layer).
// The first row is the header. Markdown and LaTeX fields are final text: escape names first
// (escape_markdown, escape_latex, escape_html). CSV fields are quoted here where they need it (RFC 4180).
#pragma once

#include <string>
#include <vector>

namespace hrssm::report {

using TextRows = std::vector<std::vector<std::string>>;

std::string markdown_text(const TextRows& rows);
std::string csv_text(const TextRows& rows);
// A tabular with a left-aligned first column, right-aligned others, \hline rules.
std::string latex_text(const TextRows& rows);
// A <table> with a <thead> row; fields are final HTML (escape_html first).
std::string html_text(const TextRows& rows);

std::string escape_markdown(const std::string& text);
std::string escape_html(const std::string& text);
// The shortest decimal form that reads back as the same double.
std::string shortest_number(double value);
// A count of frames or steps as people write it: whole numbers in full ("100000", not
// shortest_number's "1e+05"), others as shortest_number.
std::string count_text(double value);

}  // namespace hrssm::report
