// One configuration value: a YAML scalar (int, float, bool, string) or a flat list of them.
//
// The type comes from the text the way the reference's config loader sees it: "16" is an int,
// "1e-4" and "1.0" are floats, true/false are bools, anything else (or anything quoted) is a
// string. Converting to the type of a default is explicit (convert_to), so that an override of an
// integer key with "2.5" is an error instead of a silent truncation.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace YAML {
class Node;
}

namespace hrssm {

struct ConfigValue {
  enum class Kind { Int, Float, Bool, String, List };

  Kind kind = Kind::String;
  int64_t int_value = 0;
  double float_value = 0.0;
  bool bool_value = false;
  std::string string_value;  // also the original text of a scalar, kept for string conversion
  std::vector<ConfigValue> list;

  static ConfigValue of_int(int64_t v);
  static ConfigValue of_float(double v);
  static ConfigValue of_bool(bool v);
  static ConfigValue of_string(std::string v);

  // From a command-line value ("1e6", "[a, b]", "true", "dmc_cartpole_swingup").
  static ConfigValue parse(const std::string& text);
  // From a YAML node of the presets file (quoted scalars stay strings).
  static ConfigValue from_yaml(const YAML::Node& node, const std::string& key);

  // This value as `target` kind (the default's), or throws UsageError naming `key`. A list
  // target converts each element to the kind of the default's first element, when it has one.
  ConfigValue convert_to(const ConfigValue& target, const std::string& key) const;

  // Flow-style YAML that parse()/from_yaml() read back to an equal value.
  std::string to_yaml() const;

  bool operator==(const ConfigValue& other) const;
  bool operator!=(const ConfigValue& other) const { return !(*this == other); }
};

const char* kind_name(ConfigValue::Kind kind);

}  // namespace hrssm
