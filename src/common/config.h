// The run configuration: DreamerV3-style presets from configs/configs.yaml plus overrides.
//
//   Config c = Config::load({"small"}, {"seed=3", "model_lr=3e-4"});
//   int batch = c.get<int>("batch_size");
//
// `defaults` is always applied first; named presets are merged left to right, then the "k=v"
// overrides. Every key must exist in `defaults` and every value must convert to the default's
// type (see ConfigValue); otherwise UsageError, with a "did you mean" for misspelt keys.
#pragma once

#include <cstdint>
#include <string>
#include <unordered_map>
#include <vector>

#include "common/config_value.h"

namespace hrssm {

class Config {
 public:
  // From the presets embedded in the program.
  static Config load(const std::vector<std::string>& presets = {},
                     const std::vector<std::string>& overrides = {});
  // Same, from another presets document (tests, user files).
  static Config load_from_text(const std::string& presets_yaml, const std::vector<std::string>& presets,
                               const std::vector<std::string>& overrides);
  // A resolved config written by to_yaml() (e.g. <logdir>/config.yaml): the embedded defaults
  // with every key of the file applied, so keys are checked and types kept.
  static Config from_yaml_file(const std::string& path);
  static Config from_yaml_text(const std::string& resolved_yaml);

  // Names of the presets in the embedded file, in file order.
  static std::vector<std::string> preset_names();

  // Typed access. Supported T: int, int64_t, double, float, bool, std::string and std::vector
  // of int, int64_t, double, std::string. Integer access to a float key works when the value is
  // integral ("steps: 1e6"). Unknown keys and impossible types throw UsageError.
  template <typename T>
  T get(const std::string& key) const;

  bool has(const std::string& key) const { return index_.count(key) > 0; }
  const ConfigValue& value(const std::string& key) const;
  const std::vector<std::string>& keys() const { return keys_; }

  // set(key, text) converts text like an override ("1e-4", "[a, b]", "true"); the typed
  // overloads convert the value to the key's type. Unknown key or bad type: UsageError.
  void set(const std::string& key, const std::string& text);
  void set(const std::string& key, const char* text) { set(key, std::string(text)); }
  void set(const std::string& key, int value) { set_value(key, ConfigValue::of_int(value)); }
  void set(const std::string& key, int64_t value) { set_value(key, ConfigValue::of_int(value)); }
  void set(const std::string& key, double value) { set_value(key, ConfigValue::of_float(value)); }
  void set(const std::string& key, bool value) { set_value(key, ConfigValue::of_bool(value)); }
  void set_value(const std::string& key, const ConfigValue& value);
  // "key=value" as given to --set.
  void apply_override(const std::string& assignment);

  // The resolved configuration, one "key: value" line per key in defaults order.
  std::string to_yaml() const;
  void save_yaml(const std::string& path) const;

  bool operator==(const Config& other) const { return keys_ == other.keys_ && values_ == other.values_; }

 private:
  size_t slot(const std::string& key) const;  // throws the unknown-key error
  void add_default(const std::string& key, ConfigValue value);

  std::vector<std::string> keys_;
  std::vector<ConfigValue> values_;
  std::unordered_map<std::string, size_t> index_;
};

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
