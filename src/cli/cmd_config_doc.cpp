// `hrssm config-doc`: the configuration reference (docs/configuration.md), generated from the
// embedded configs/configs.yaml so that the page cannot drift from the file: every key with its
// default, type and comment, every preset's changes, the aliases and the retired names.
// tests/cli/config_doc_test.cpp fails while the committed page differs from this output.
#include <algorithm>
#include <cstdio>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "cli/command.h"
#include "common/config.h"
#include "common/configs_embedded.h"

namespace hrssm::cli {
namespace {

// One line of configs.yaml: indentation, key, raw value text and trailing comment.
struct YamlLine {
  int indent = 0;
  std::string key, value, comment;
  bool comment_only = false, blank = false;
};

std::string trim(const std::string& s) {
  const size_t a = s.find_first_not_of(" \t");
  if (a == std::string::npos) return "";
  return s.substr(a, s.find_last_not_of(" \t") - a + 1);
}

// The comment starts at the first '#' after whitespace outside quotes.
size_t comment_start(const std::string& s) {
  bool quoted = false;
  for (size_t i = 0; i < s.size(); ++i) {
    if (s[i] == '"') quoted = !quoted;
    if (!quoted && s[i] == '#' && (i == 0 || s[i - 1] == ' ')) return i;
  }
  return std::string::npos;
}

YamlLine parse_line(const std::string& raw) {
  YamlLine line;
  const std::string body = trim(raw);
  if (body.empty()) {
    line.blank = true;
    return line;
  }
  line.indent = static_cast<int>(raw.find_first_not_of(' '));
  const size_t hash = comment_start(raw);
  if (hash != std::string::npos) line.comment = trim(raw.substr(hash + 1));
  const std::string code = trim(raw.substr(0, hash));
  line.comment_only = code.empty();
  const size_t colon = code.find(':');
  if (colon != std::string::npos) {
    line.key = code.substr(0, colon);
    line.value = trim(code.substr(colon + 1));
  } else {
    line.value = code;  // a continuation line (the retired list)
  }
  return line;
}

std::vector<YamlLine> yaml_lines() {
  std::vector<YamlLine> lines;
  std::istringstream in(embedded_configs_yaml());
  for (std::string raw; std::getline(in, raw);) lines.push_back(parse_line(raw));
  return lines;
}

// The full-line comments right above line `at` (a top-level section's description).
std::string comment_above(const std::vector<YamlLine>& lines, size_t at) {
  size_t first = at;
  while (first > 0 && lines[first - 1].comment_only) --first;
  std::string text;
  for (size_t i = first; i < at; ++i) text += (text.empty() ? "" : " ") + lines[i].comment;
  return text;
}

size_t section_line(const std::vector<YamlLine>& lines, const std::string& name) {
  for (size_t i = 0; i < lines.size(); ++i)
    if (!lines[i].blank && !lines[i].comment_only && lines[i].indent == 0 && lines[i].key == name) return i;
  throw std::logic_error("configs.yaml has no top-level '" + name + "'");
}

// The lines of a top-level section, up to the next top-level key.
std::vector<YamlLine> section_body(const std::vector<YamlLine>& lines, size_t header) {
  std::vector<YamlLine> body;
  for (size_t i = header + 1; i < lines.size(); ++i) {
    if (!lines[i].blank && !lines[i].comment_only && lines[i].indent == 0) break;
    body.push_back(lines[i]);
  }
  while (!body.empty() && (body.back().blank || body.back().comment_only)) body.pop_back();
  return body;
}

// Table-cell text: pipes escaped; in prose also what Markdown would read as HTML or emphasis.
std::string escaped(const std::string& text, bool prose) {
  std::string out;
  for (char c : text) {
    if (c == '|') out += "\\|";
    else if (prose && c == '<') out += "&lt;";
    else if (prose && c == '>') out += "&gt;";
    else if (prose && c == '*') out += "\\*";
    else out += c;
  }
  return out;
}

std::string cell(const std::string& text) { return escaped(text, true); }
std::string code(const std::string& text) { return "`" + escaped(text, false) + "`"; }

const char* type_name(ConfigValue::Kind kind) {
  switch (kind) {
    case ConfigValue::Kind::Int: return "int";
    case ConfigValue::Kind::Float: return "float";
    case ConfigValue::Kind::Bool: return "bool";
    case ConfigValue::Kind::String: return "string";
    case ConfigValue::Kind::List: return "list";
  }
  return "";
}

struct Block {
  std::string name, comment;
  std::vector<std::string> notes;
  std::vector<YamlLine> keys;
};

// The defaults, grouped by block ("" = the top-level keys), in file order.
std::vector<Block> default_blocks(const std::vector<YamlLine>& lines) {
  std::vector<Block> blocks{{"", "", {}, {}}};
  for (const auto& line : section_body(lines, section_line(lines, "defaults"))) {
    if (line.blank) continue;
    if (line.comment_only) {
      blocks.back().notes.push_back(line.comment);
    } else if (line.indent == 2 && line.value.empty()) {
      blocks.push_back({line.key, line.comment, {}, {}});
    } else if (line.indent == 2) {
      blocks.front().keys.push_back(line);
    } else {
      blocks.back().keys.push_back(line);
    }
  }
  return blocks;
}

void print_block(const Block& block, const Config& defaults, std::vector<std::string>& seen) {
  std::printf("### %s\n\n", block.name.empty() ? "Top level" : code(block.name).c_str());
  if (!block.comment.empty()) std::printf("%s\n\n", cell(block.comment).c_str());
  for (const auto& note : block.notes) std::printf("%s\n\n", cell(note).c_str());
  std::printf("| key | default | type | meaning |\n|---|---|---|---|\n");
  for (const auto& line : block.keys) {
    const std::string key = block.name.empty() ? line.key : block.name + "." + line.key;
    if (!defaults.has(key)) throw std::logic_error("configs.yaml scan found '" + key + "', the loader did not");
    seen.push_back(key);
    std::printf("| %s | %s | %s | %s |\n", code(key).c_str(), code(line.value).c_str(),
                type_name(defaults.value(key).kind), cell(line.comment).c_str());
  }
  std::printf("\n");
}

void print_defaults(const std::vector<YamlLine>& lines, const Config& defaults) {
  std::printf("## Keys and defaults\n\n");
  std::vector<std::string> seen;
  for (const auto& block : default_blocks(lines)) print_block(block, defaults, seen);
  std::sort(seen.begin(), seen.end());
  std::vector<std::string> loaded = defaults.keys();
  std::sort(loaded.begin(), loaded.end());
  if (seen != loaded) throw std::logic_error("configs.yaml scan and the config loader disagree on the keys");
}

void print_presets(const std::vector<YamlLine>& lines, const Config& defaults) {
  std::printf("## Presets\n\n");
  std::printf("Each table lists the keys whose value differs from the defaults.\n\n");
  for (const auto& name : Config::preset_names()) {
    std::printf("### %s\n\n", code(name).c_str());
    const std::string about = comment_above(lines, section_line(lines, name));
    if (!about.empty()) std::printf("%s\n\n", cell(about).c_str());
    const Config preset = Config::load({name});
    std::vector<std::string> rows;
    for (const auto& key : defaults.keys()) {
      if (preset.value(key) == defaults.value(key)) continue;
      rows.push_back("| " + code(key) + " | " + code(preset.value(key).to_yaml()) + " | " +
                     code(defaults.value(key).to_yaml()) + " |");
    }
    if (rows.empty()) {
      std::printf("The defaults, unchanged.\n\n");
      continue;
    }
    std::printf("| key | value | default |\n|---|---|---|\n");
    for (const auto& row : rows) std::printf("%s\n", row.c_str());
    std::printf("\n");
  }
}

std::string joined(const std::vector<std::string>& names) {
  std::string out;
  for (const auto& n : names) out += (out.empty() ? "" : ", ") + code(n);
  return out;
}

void print_aliases(const std::vector<YamlLine>& lines, const Config& defaults) {
  const size_t header = section_line(lines, "aliases");
  std::printf("## Aliases\n\n%s\n\n| name | stands for |\n|---|---|\n", cell(comment_above(lines, header)).c_str());
  for (const auto& line : section_body(lines, header)) {
    if (line.blank || line.comment_only) continue;
    std::printf("| %s | %s |\n", code(line.key).c_str(), joined(defaults.resolve(line.key)).c_str());
  }
  std::printf("\n");
}

void print_retired(const std::vector<YamlLine>& lines) {
  const size_t header = section_line(lines, "retired");
  std::string list = lines[header].value;
  for (const auto& line : section_body(lines, header)) list += " " + line.value;
  std::vector<std::string> names;
  std::string name;
  for (char c : list) {
    if (c == ',' || c == ']') {
      if (!trim(name).empty()) names.push_back(trim(name));
      name.clear();
    } else if (c != '[') {
      name += c;
    }
  }
  std::printf("## Retired keys\n\n%s\n\n%s\n", cell(comment_above(lines, header)).c_str(), joined(names).c_str());
}

void print_header() {
  std::printf(
      "# Configuration reference\n\n"
      "<!-- Generated by `hrssm config-doc` from configs/configs.yaml; do not edit by hand. After\n"
      "changing that file run `configs/embed.sh`, rebuild, and `build/hrssm config-doc >\n"
      "docs/configuration.md` (the test ConfigDoc.PageIsTheGeneratedOne fails while they differ). -->\n\n"
      "A run's configuration is `defaults`, then each `--preset` (several merge left to right), then\n"
      "every `--set key=value`, then the command's flags (each flag is a key, `--help` names it).\n"
      "Keys are `block.key` (`--set rssm.deter=256`) or top-level (`--set seed=3`); the aliases below\n"
      "are accepted too. A value must convert to its key's type: an int takes integral numbers\n"
      "(`1e3`), a float any number, a bool `true`/`false`, a list `[a, b]`. An unknown key is an error\n"
      "with the closest known key. The resolved configuration is saved as `<logdir>/config.yaml`.\n\n");
}

CommandRegistration reg("config-doc",
                        "Print the configuration reference (docs/configuration.md) as Markdown, generated "
                        "from the embedded configs.yaml",
                        [](CLI::App&) {
                          return [] {
                            const auto lines = yaml_lines();
                            const Config defaults = Config::load();
                            print_header();
                            print_defaults(lines, defaults);
                            print_presets(lines, defaults);
                            print_aliases(lines, defaults);
                            print_retired(lines);
                            return 0;
                          };
                        });

}  // namespace
}  // namespace hrssm::cli
