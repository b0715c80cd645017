#include "common/config.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <fstream>
#include <sstream>
#include <stdexcept>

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

// A mapping key as a name. A key that is a list or mapping ("[a]: 1") made as<std::string>()
// throw YAML::BadConversion past every UsageError handler (found by fuzz/fuzz_config_yaml).
std::string key_name(const YAML::Node& key) {
  if (!key.IsScalar()) throw UsageError("a config key must be a name, not a list or mapping");
  return key.Scalar();
}

std::string with_suggestion(const std::string& message, const std::string& name,
                            const std::vector<std::string>& candidates) {
  const std::string best = closest_name(name, candidates);
  return best.empty() ? message : message + "; did you mean '" + best + "'?";
}

// Top-level names of the presets document that are not presets.
bool is_reserved_section(const std::string& name) {
  return name == "defaults" || name == "aliases" || name == "retired";
}

std::string block_of(const std::string& key) {
  const size_t dot = key.find('.');
  return dot == std::string::npos ? "" : key.substr(0, dot);
}

}  // namespace

// Builds Configs from YAML documents: the defaults (nested blocks flattened to "block.key"),
// the aliases and retired names, presets and resolved files.
class ConfigLoader {
 public:
  explicit ConfigLoader(Config& config) : config_(config) {}

  void read_defaults(const YAML::Node& defaults) {
    if (!defaults || !defaults.IsMap()) throw UsageError("config presets: no 'defaults' mapping");
    for (const auto& entry : defaults) {
      const std::string name = key_name(entry.first);
      if (entry.second.IsMap()) {
        for (const auto& inner : entry.second) {
          const std::string key = name + "." + key_name(inner.first);
          if (inner.second.IsMap()) throw UsageError("config defaults: '" + key + "' nests deeper than one block");
          config_.add_default(key, ConfigValue::from_yaml(inner.second, key));
        }
      } else {
        config_.add_default(name, ConfigValue::from_yaml(entry.second, name));
      }
    }
  }

  void read_aliases(const YAML::Node& aliases, const YAML::Node& retired) {
    if (aliases && aliases.IsMap()) {
      for (const auto& entry : aliases) {
        const std::string name = key_name(entry.first);
        std::vector<std::string> targets;
        if (entry.second.IsSequence()) {
          for (const auto& t : entry.second) targets.push_back(t.as<std::string>());
        } else {
          targets.push_back(entry.second.as<std::string>());
        }
        for (const auto& t : targets) {
          if (!config_.index_.count(t))
            throw UsageError("config aliases: '" + name + "' names the unknown key '" + t + "'");
        }
        config_.aliases_[name] = targets;
      }
    }
    if (retired && retired.IsSequence()) {
      for (const auto& r : retired) config_.retired_.push_back(r.as<std::string>());
    }
  }

  // Applies a preset or a resolved file: nested blocks, "block.key" names and aliases.
  void apply(const YAML::Node& node, const std::string& where, bool drop_retired) {
    if (node.IsNull()) return;
    if (!node.IsMap()) throw UsageError("config " + where + " is not a mapping");
    for (const auto& entry : node) {
      const std::string name = key_name(entry.first);
      try {
        if (entry.second.IsMap()) {
          if (config_.block_keys(name).empty())
            throw UsageError(with_suggestion("unknown config block '" + name + "'", name, block_names()));
          for (const auto& inner : entry.second)
            set_leaf(name + "." + key_name(inner.first), inner.second, drop_retired);
        } else {
          set_leaf(name, entry.second, drop_retired);
        }
      } catch (const UsageError& e) {
        throw UsageError(std::string(e.what()) + " (in " + where + ")");
      }
    }
  }

 private:
  void set_leaf(const std::string& name, const YAML::Node& value, bool drop_retired) {
    if (drop_retired && is_retired(name)) {
      migrate_retired(name, value);
      return;
    }
    config_.set_value(name, ConfigValue::from_yaml(value, name));
  }

  bool is_retired(const std::string& name) const {
    return std::find(config_.retired_.begin(), config_.retired_.end(), name) != config_.retired_.end();
  }

  // Version-1 switches that became loss scales: nomlr / nosimsr = true means the term is off.
  void migrate_retired(const std::string& name, const YAML::Node& value) {
    const ConfigValue v = ConfigValue::from_yaml(value, name);
    const bool on = v.kind == ConfigValue::Kind::Bool && v.bool_value;
    if (name == "nomlr" && on) config_.set("loss_scales.mbr", 0.0);
    if (name == "nosimsr" && on) config_.set("loss_scales.simsr", 0.0);
  }

  std::vector<std::string> block_names() const {
    std::vector<std::string> names;
    for (const auto& k : config_.keys_) {
      const std::string b = block_of(k);
      if (!b.empty() && std::find(names.begin(), names.end(), b) == names.end()) names.push_back(b);
    }
    return names;
  }

  Config& config_;
};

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

const Config& config_defaults() {
  static const Config defaults = Config::load();
  return defaults;
}

int Config::current_version() { return config_defaults().get<int>("config_version"); }

Config Config::load(const std::vector<std::string>& presets, const std::vector<std::string>& overrides) {
  return load_from_text(embedded_configs_yaml(), presets, overrides);
}

Config Config::load_from_text(const std::string& presets_yaml, const std::vector<std::string>& presets,
                              const std::vector<std::string>& overrides) {
  const YAML::Node root = parse_document(presets_yaml, "config presets");
  Config config;
  ConfigLoader loader(config);
  loader.read_defaults(root["defaults"]);
  loader.read_aliases(root["aliases"], root["retired"]);
  std::vector<std::string> names;
  for (const auto& entry : root) {
    const std::string name = key_name(entry.first);
    if (!is_reserved_section(name)) names.push_back(name);
  }
  for (const auto& name : presets) {
    if (is_reserved_section(name) || !root[name])
      throw UsageError(with_suggestion("unknown config preset '" + name + "'", name, names));
    loader.apply(root[name], "preset '" + name + "'", /*drop_retired=*/false);
  }
  for (const auto& assignment : overrides) config.apply_override(assignment);
  return config;
}

Config Config::from_yaml_text(const std::string& resolved_yaml) {
  const YAML::Node root = parse_document(resolved_yaml, "resolved config");
  Config config = config_defaults();
  int version = 1;  // files without the key predate it
  if (root["config_version"]) {
    try {
      version = root["config_version"].as<int>();
    } catch (const YAML::Exception&) {
      throw UsageError("config_version is not an integer");
    }
  }
  if (version > current_version())
    throw UsageError("config_version " + std::to_string(version) + " was written by a newer hrssm (this one reads up to " +
                     std::to_string(current_version()) + ")");
  if (version < 1) throw UsageError("config_version " + std::to_string(version) + " does not exist");
  ConfigLoader(config).apply(root, "resolved config", /*drop_retired=*/version == 1);
  config.set("config_version", current_version());  // migrated: saved again in today's layout
  config.explicit_.clear();  // a saved run is not a command line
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
  std::vector<std::string> names;
  for (const auto& entry : parse_document(embedded_configs_yaml(), "config presets")) {
    const std::string name = key_name(entry.first);
    if (!is_reserved_section(name)) names.push_back(name);
  }
  return names;
}

void Config::add_default(const std::string& key, ConfigValue value) {
  if (index_.count(key)) throw UsageError("config defaults: key '" + key + "' appears twice");
  index_[key] = keys_.size();
  keys_.push_back(key);
  values_.push_back(std::move(value));
}

std::vector<std::string> Config::resolve(const std::string& name) const {
  if (index_.count(name)) return {name};
  const auto alias = aliases_.find(name);
  if (alias != aliases_.end()) return alias->second;
  std::vector<std::string> candidates = keys_;
  for (const auto& [a, targets] : aliases_) candidates.push_back(a);
  throw UsageError(with_suggestion("unknown config key '" + name + "'", name, candidates));
}

bool Config::has(const std::string& key) const { return index_.count(key) > 0 || aliases_.count(key) > 0; }

size_t Config::slot(const std::string& key) const { return index_.at(resolve(key).front()); }

std::vector<std::string> Config::block_keys(const std::string& block) const {
  std::vector<std::string> out;
  for (const auto& k : keys_) {
    if (block_of(k) == block) out.push_back(k);
  }
  return out;
}

const ConfigValue& Config::value(const std::string& key) const { return values_[slot(key)]; }

void Config::set_canonical(const std::string& key, const ConfigValue& value) {
  const size_t i = index_.at(key);
  values_[i] = value.convert_to(values_[i], key);
  explicit_.insert(key);
}

void Config::set_value(const std::string& key, const ConfigValue& value) {
  for (const auto& k : resolve(key)) set_canonical(k, value);
}

void Config::set(const std::string& key, const std::string& text) { set_value(key, ConfigValue::parse(text)); }

std::vector<std::string> Config::apply_override(const std::string& assignment) {
  const size_t eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0)
    throw UsageError("config override '" + assignment + "' is not of the form key=value");
  const std::string key = assignment.substr(0, eq);
  set(key, assignment.substr(eq + 1));
  return resolve(key);
}

std::string Config::to_yaml() const {
  std::string out = "# resolved hrssm configuration (configs/configs.yaml layout)\n";
  for (size_t i = 0; i < keys_.size(); ++i) {
    if (block_of(keys_[i]).empty()) out += keys_[i] + ": " + values_[i].to_yaml() + "\n";
  }
  std::string block;
  for (size_t i = 0; i < keys_.size(); ++i) {
    const std::string b = block_of(keys_[i]);
    if (b.empty()) continue;
    if (b != block) out += b + ":\n", block = b;
    out += "  " + keys_[i].substr(b.size() + 1) + ": " + values_[i].to_yaml() + "\n";
  }
  return out;
}

void Config::save_yaml(const std::string& path) const {
  std::ofstream out(path);
  out << to_yaml();
  if (!out.flush()) throw UsageError("cannot write config file '" + path + "'");
}

ConfigBlock::ConfigBlock(const Config& config, std::string block) : config_(config), name_(std::move(block)) {
  if (config_.block_keys(name_).empty()) throw UsageError("config has no block '" + name_ + "'");
}

void ConfigBlock::expect_all_read() const {
  std::string unread;
  for (const auto& key : config_.block_keys(name_)) {
    const std::string relative = key.substr(name_.size() + 1);
    if (!read_.count(relative)) unread += (unread.empty() ? "" : ", ") + key;
  }
  if (!unread.empty())
    throw std::logic_error("config block '" + name_ + "': nothing reads " + unread +
                           " (remove it from configs/configs.yaml or read it)");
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
