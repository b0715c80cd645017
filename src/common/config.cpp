#include "common/config.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <fstream>
#include <sstream>

#include "common/error.h"
#include "common/configs_embedded.h"

namespace hrssm {
namespace {

YAML::Node parse_document(const std::string& text, const std::string& what) {
  try {
    YAML::Node root = YAML::Load(text);
    if (!root.IsMap()) throw UsageError(what + ": expected a mapping at the top level");
    return root;
  } catch (const YAML::Exception& e) {
    throw UsageError(what + ": " + e.what());
  }
}

std::string with_suggestion(const std::string& message, const std::string& name,
                            const std::vector<std::string>& candidates) {
  const std::string best = closest_name(name, candidates);
  return best.empty() ? message : message + "; did you mean '" + best + "'?";
}

std::vector<std::string> top_level_names(const YAML::Node& root) {
  std::vector<std::string> names;
  for (const auto& entry : root) names.push_back(entry.first.as<std::string>());
  return names;
}

// Applies one preset mapping; its keys must already exist (come from defaults).
void apply_preset(Config& config, const YAML::Node& preset, const std::string& name) {
  if (preset.IsNull()) return;
  if (!preset.IsMap()) throw UsageError("config preset '" + name + "' is not a mapping");
  for (const auto& entry : preset) {
    const std::string key = entry.first.as<std::string>();
    try {
      config.set_value(key, ConfigValue::from_yaml(entry.second, key));
    } catch (const UsageError& e) {
      throw UsageError(std::string(e.what()) + " (in preset '" + name + "')");
    }
  }
}

}  // namespace

size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<size_t> row(b.size() + 1);
  for (size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (size_t i = 1; i <= a.size(); ++i) {
    size_t diagonal = row[0];
    row[0] = i;
    for (size_t j = 1; j <= b.size(); ++j) {
      const size_t substitution = diagonal + (a[i - 1] != b[j - 1]);
      diagonal = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, substitution});
    }
  }
  return row[b.size()];
}

std::string closest_name(const std::string& name, const std::vector<std::string>& candidates) {
  std::string best;
  size_t best_distance = SIZE_MAX;
  for (const auto& c : candidates) {
    const size_t d = edit_distance(name, c);
    if (d < best_distance) best_distance = d, best = c;
  }
  // A third of the name's length (at least 2 edits) separates typos from unrelated names.
  const size_t limit = std::max<size_t>(2, name.size() / 3);
  return best_distance <= limit ? best : "";
}

Config Config::load(const std::vector<std::string>& presets, const std::vector<std::string>& overrides) {
  return load_from_text(embedded_configs_yaml(), presets, overrides);
}

Config Config::load_from_text(const std::string& presets_yaml, const std::vector<std::string>& presets,
                              const std::vector<std::string>& overrides) {
  const YAML::Node root = parse_document(presets_yaml, "config presets");
  const YAML::Node defaults = root["defaults"];
  if (!defaults || !defaults.IsMap()) throw UsageError("config presets: no 'defaults' mapping");
  Config config;
  for (const auto& entry : defaults) {
    const std::string key = entry.first.as<std::string>();
    config.add_default(key, ConfigValue::from_yaml(entry.second, key));
  }
  const std::vector<std::string> names = top_level_names(root);
  for (const auto& name : presets) {
    if (!root[name])
      throw UsageError(with_suggestion("unknown config preset '" + name + "'", name, names));
    apply_preset(config, root[name], name);
  }
  for (const auto& assignment : overrides) config.apply_override(assignment);
  return config;
}

Config Config::from_yaml_text(const std::string& resolved_yaml) {
  const YAML::Node root = parse_document(resolved_yaml, "resolved config");
  Config config = load();
  apply_preset(config, root, "resolved config");
  return config;
}

Config Config::from_yaml_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw UsageError("cannot read config file '" + path + "'");
  std::stringstream text;
  text << in.rdbuf();
  try {
    return from_yaml_text(text.str());
  } catch (const UsageError& e) {
    throw UsageError("config file '" + path + "': " + e.what());
  }
}

std::vector<std::string> Config::preset_names() {
  return top_level_names(parse_document(embedded_configs_yaml(), "config presets"));
}

void Config::add_default(const std::string& key, ConfigValue value) {
  if (index_.count(key)) throw UsageError("config defaults: key '" + key + "' appears twice");
  index_[key] = keys_.size();
  keys_.push_back(key);
  values_.push_back(std::move(value));
}

size_t Config::slot(const std::string& key) const {
  const auto it = index_.find(key);
  if (it == index_.end()) throw UsageError(with_suggestion("unknown config key '" + key + "'", key, keys_));
  return it->second;
}

const ConfigValue& Config::value(const std::string& key) const { return values_[slot(key)]; }

void Config::set_value(const std::string& key, const ConfigValue& value) {
  const size_t i = slot(key);
  values_[i] = value.convert_to(values_[i], key);
}

void Config::set(const std::string& key, const std::string& text) { set_value(key, ConfigValue::parse(text)); }

void Config::apply_override(const std::string& assignment) {
  const size_t eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0)
    throw UsageError("config override '" + assignment + "' is not of the form key=value");
  set(assignment.substr(0, eq), assignment.substr(eq + 1));
}

std::string Config::to_yaml() const {
  std::string out = "# resolved hrssm configuration\n";
  for (size_t i = 0; i < keys_.size(); ++i) out += keys_[i] + ": " + values_[i].to_yaml() + "\n";
  return out;
}

void Config::save_yaml(const std::string& path) const {
  std::ofstream out(path);
  out << to_yaml();
  if (!out.flush()) throw UsageError("cannot write config file '" + path + "'");
}

// ---- typed getters ----

namespace {

[[noreturn]] void get_error(const std::string& key, const ConfigValue& v, const char* wanted) {
  throw UsageError("config key '" + key + "' is " + kind_name(v.kind) + " ('" + v.to_yaml() + "'), not " + wanted);
}

int64_t as_int(const std::string& key, const ConfigValue& v) {
  return v.convert_to(ConfigValue::of_int(0), key).int_value;
}

double as_float(const std::string& key, const ConfigValue& v) {
  if (v.kind != ConfigValue::Kind::Int && v.kind != ConfigValue::Kind::Float) get_error(key, v, "a number");
  return v.kind == ConfigValue::Kind::Int ? static_cast<double>(v.int_value) : v.float_value;
}

const std::vector<ConfigValue>& as_list(const std::string& key, const ConfigValue& v) {
  if (v.kind != ConfigValue::Kind::List) get_error(key, v, "a list");
  return v.list;
}

template <typename T, typename F>
std::vector<T> map_list(const std::string& key, const ConfigValue& v, F element) {
  std::vector<T> out;
  for (const auto& e : as_list(key, v)) out.push_back(static_cast<T>(element(key, e)));
  return out;
}

}  // namespace

template <>
int64_t Config::get<int64_t>(const std::string& key) const { return as_int(key, value(key)); }
template <>
int Config::get<int>(const std::string& key) const {
  const int64_t v = as_int(key, value(key));
  if (v < INT32_MIN || v > INT32_MAX) throw UsageError("config key '" + key + "' does not fit an int");
  return static_cast<int>(v);
}
template <>
double Config::get<double>(const std::string& key) const { return as_float(key, value(key)); }
template <>
float Config::get<float>(const std::string& key) const { return static_cast<float>(as_float(key, value(key))); }
template <>
bool Config::get<bool>(const std::string& key) const {
  const ConfigValue& v = value(key);
  if (v.kind != ConfigValue::Kind::Bool) get_error(key, v, "a bool");
  return v.bool_value;
}
template <>
std::string Config::get<std::string>(const std::string& key) const {
  const ConfigValue& v = value(key);
  if (v.kind == ConfigValue::Kind::List) get_error(key, v, "a string");
  return v.string_value;
}
template <>
std::vector<int64_t> Config::get<std::vector<int64_t>>(const std::string& key) const {
  return map_list<int64_t>(key, value(key), as_int);
}
template <>
std::vector<int> Config::get<std::vector<int>>(const std::string& key) const {
  return map_list<int>(key, value(key), as_int);
}
template <>
std::vector<double> Config::get<std::vector<double>>(const std::string& key) const {
  return map_list<double>(key, value(key), as_float);
}
template <>
std::vector<std::string> Config::get<std::vector<std::string>>(const std::string& key) const {
  std::vector<std::string> out;
  for (const auto& e : as_list(key, value(key))) out.push_back(e.string_value);
  return out;
}

}  // namespace hrssm
