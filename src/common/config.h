// The run configuration: DreamerV3-style presets from configs/configs.yaml plus overrides.
//
//   Config c = Config::load({"small"}, {"seed=3", "model.lr=3e-4"});
//   int batch = c.get<int>("batch_size");
//   ConfigBlock rssm(c, "rssm");                // one module's block
//   int64_t deter = rssm.get<int64_t>("deter");  // "rssm.deter"
//
// Keys are top-level ("seed") or "block.key" ("rssm.deter"); the YAML nests blocks
// (`rssm: {deter: 512}`). `defaults` is applied first; named presets are merged left to right,
// then the "k=v" overrides. Every key must exist in `defaults` (or be an alias from the file's
// `aliases` mapping, which names one or several keys) and every value must convert to the
// default's type (see ConfigValue); otherwise UsageError, with a "did you mean" for misspelt keys.
//
// A saved config.yaml carries `config_version`; files of version 1 (the flat layout, without the
// key) load through the aliases, with the file's `retired` keys dropped.
#pragma once

#include <cstdint>
#include <map>
#include <set>
#include <string>
#include <unordered_map>
#include <vector>

#include "common/config_value.h"

namespace hrssm {

class Config {
 public:
  // The layout version this program writes (defaults.config_version).
  static int current_version();

  // From the presets embedded in the program.
  static Config load(const std::vector<std::string>& presets = {},
                     const std::vector<std::string>& overrides = {});
  // Same, from another presets document (tests, user files).
  static Config load_from_text(const std::string& presets_yaml, const std::vector<std::string>& presets,
                               const std::vector<std::string>& overrides);
  // A resolved config written by to_yaml() (e.g. <logdir>/config.yaml): the embedded defaults
  // with every key of the file applied, so keys are checked and types kept. A version-1 file is
  // migrated (aliases, retired keys); a version newer than current_version() is a UsageError.
  static Config from_yaml_file(const std::string& path);
  static Config from_yaml_text(const std::string& resolved_yaml);

  // Names of the presets in the embedded file, in file order (not `defaults`, `aliases`, `retired`).
  static std::vector<std::string> preset_names();

  // Typed access. Supported T: int, int64_t, double, float, bool, std::string and std::vector
  // of int, int64_t, double, std::string. Integer access to a float key works when the value is
  // integral ("steps: 1e6"). Unknown keys and impossible types throw UsageError. Aliases are
  // accepted (an alias of several keys reads the first).
  template <typename T>
  T get(const std::string& key) const;

  // `key` names a key or an alias.
  bool has(const std::string& key) const;
  const ConfigValue& value(const std::string& key) const;
  // Every key in defaults order.
  const std::vector<std::string>& keys() const { return keys_; }
  // The keys of one block ("rssm" -> "rssm.deter", ...), in defaults order; empty if none.
  std::vector<std::string> block_keys(const std::string& block) const;
  // The canonical keys `name` stands for (itself, or what an alias names); UsageError if neither.
  std::vector<std::string> resolve(const std::string& name) const;

  // set(key, text) converts text like an override ("1e-4", "[a, b]", "true"); the typed
  // overloads convert the value to the key's type. Unknown key or bad type: UsageError.
  void set(const std::string& key, const std::string& text);
  void set(const std::string& key, const char* text) { set(key, std::string(text)); }
  void set(const std::string& key, int value) { set_value(key, ConfigValue::of_int(value)); }
  void set(const std::string& key, int64_t value) { set_value(key, ConfigValue::of_int(value)); }
  void set(const std::string& key, double value) { set_value(key, ConfigValue::of_float(value)); }
  void set(const std::string& key, bool value) { set_value(key, ConfigValue::of_bool(value)); }
  void set_value(const std::string& key, const ConfigValue& value);
  // "key=value" as given to --set. Returns the canonical keys it set.
  std::vector<std::string> apply_override(const std::string& assignment);

  // The canonical keys set since the defaults: by presets, overrides and set() after load(), and
  // by set() after from_yaml_*() (the file's own keys are not counted). Resume compares these
  // with the saved run: what the command line asked for explicitly.
  const std::set<std::string>& explicit_keys() const { return explicit_; }

  // The resolved configuration as nested YAML (top-level keys, then one mapping per block) that
  // from_yaml_text() reads back to an equal Config.
  std::string to_yaml() const;
  void save_yaml(const std::string& path) const;

  bool operator==(const Config& other) const { return keys_ == other.keys_ && values_ == other.values_; }
  bool operator!=(const Config& other) const { return !(*this == other); }

 private:
  size_t slot(const std::string& key) const;  // canonical key only; throws the unknown-key error
  void add_default(const std::string& key, ConfigValue value);
  void set_canonical(const std::string& key, const ConfigValue& value);

  std::vector<std::string> keys_;
  std::vector<ConfigValue> values_;
  std::unordered_map<std::string, size_t> index_;
  std::map<std::string, std::vector<std::string>> aliases_;
  std::vector<std::string> retired_;
  std::set<std::string> explicit_;

  friend class ConfigLoader;
};

// One module's block of a Config, read through typed getters. Every module that owns a block
// reads it through one of these and calls expect_all_read() at the end, so a key in
// configs.yaml that nothing reads is an error (the config tests build every module's options).
class ConfigBlock {
 public:
  // UsageError when the config has no key in `block`.
  ConfigBlock(const Config& config, std::string block);

  // `key` is relative to the block ("deter" in block "rssm").
  template <typename T>
  T get(const std::string& key) const {
    read_.insert(key);
    return config_.get<T>(name_ + "." + key);
  }
  const std::string& name() const { return name_; }
  const Config& config() const { return config_; }
  // std::logic_error naming the block's keys that were not read.
  void expect_all_read() const;

 private:
  const Config& config_;
  std::string name_;
  mutable std::set<std::string> read_;
};

// The embedded default of `key` (the `defaults` mapping, no preset). Option structs initialise
// their fields from it, so configs/configs.yaml is the one place a default number lives.
const Config& config_defaults();
template <typename T>
T config_default(const std::string& key) {
  return config_defaults().get<T>(key);
}

// The supported get<T> types (defined in config.cpp).
template <> int Config::get<int>(const std::string&) const;
template <> int64_t Config::get<int64_t>(const std::string&) const;
template <> double Config::get<double>(const std::string&) const;
template <> float Config::get<float>(const std::string&) const;
template <> bool Config::get<bool>(const std::string&) const;
template <> std::string Config::get<std::string>(const std::string&) const;
template <> std::vector<int> Config::get<std::vector<int>>(const std::string&) const;
template <> std::vector<int64_t> Config::get<std::vector<int64_t>>(const std::string&) const;
template <> std::vector<double> Config::get<std::vector<double>>(const std::string&) const;
template <> std::vector<std::string> Config::get<std::vector<std::string>>(const std::string&) const;

// Levenshtein distance, for "did you mean" suggestions.
size_t edit_distance(const std::string& a, const std::string& b);
// The closest candidate if it is close enough to be a plausible typo, else "".
std::string closest_name(const std::string& name, const std::vector<std::string>& candidates);

}  // namespace hrssm
