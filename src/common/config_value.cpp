#include "common/config_value.h"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <regex>

#include "common/error.h"

namespace hrssm {
namespace {

bool is_bool_text(const std::string& s, bool& value) {
  if (s == "true" || s == "True" || s == "TRUE") return value = true, true;
  if (s == "false" || s == "False" || s == "FALSE") return value = false, true;
  return false;
}

bool is_int_text(const std::string& s) {
  static const std::regex pattern("[-+]?[0-9]+");
  return std::regex_match(s, pattern);
}

bool is_float_text(const std::string& s) {
  static const std::regex pattern("[-+]?([0-9]+\\.?[0-9]*|\\.[0-9]+)([eE][-+]?[0-9]+)?");
  return std::regex_match(s, pattern);
}

// YAML's spellings of infinity and NaN, which format_float writes: "1e400" overflows to inf and
// was written as ".inf", which then read back as a string (found by fuzz/fuzz_config_set).
bool is_special_float_text(const std::string& s, double& value) {
  static const std::regex inf("[-+]?\\.(inf|Inf|INF)"), nan("\\.(nan|NaN|NAN)");
  if (std::regex_match(s, inf)) return value = s[0] == '-' ? -HUGE_VAL : HUGE_VAL, true;
  if (std::regex_match(s, nan)) return value = std::nan(""), true;
  return false;
}

// Classifies an unquoted scalar.
ConfigValue classify_plain(const std::string& s) {
  bool b;
  if (is_bool_text(s, b)) return ConfigValue::of_bool(b);
  if (is_int_text(s)) {
    errno = 0;
    const long long v = std::strtoll(s.c_str(), nullptr, 10);
    if (errno == 0) {
      ConfigValue out = ConfigValue::of_int(v);
      out.string_value = s;
      return out;
    }
  }
  double special = 0.0;
  const bool plain_float = is_float_text(s);
  if (plain_float || is_special_float_text(s, special)) {
    ConfigValue out = ConfigValue::of_float(plain_float ? std::strtod(s.c_str(), nullptr) : special);
    out.string_value = s;
    return out;
  }
  return ConfigValue::of_string(s);
}

bool is_integral(double v) { return std::isfinite(v) && std::floor(v) == v && std::fabs(v) < 9.2e18; }

// Shortest decimal form that reads back to the same double, always recognisable as a float.
std::string format_float(double v) {
  if (std::isnan(v)) return ".nan";
  if (std::isinf(v)) return v > 0 ? ".inf" : "-.inf";
  char buf[40];
  if (is_integral(v) && std::fabs(v) < 1e16) {  // 1e6 -> "1000000.0", as Python prints it
    std::snprintf(buf, sizeof buf, "%.1f", v);
    return buf;
  }
  for (int precision = 1; precision <= 17; ++precision) {
    std::snprintf(buf, sizeof buf, "%.*g", precision, v);
    if (std::strtod(buf, nullptr) == v) break;
  }
  std::string s = buf;
  if (s.find_first_of(".e") == std::string::npos) s += ".0";
  return s;
}

// Strings are written bare when they read back as the same string, else double-quoted.
std::string format_string(const std::string& s) {
  static const std::regex bare("[A-Za-z_/][A-Za-z0-9_./:-]*");
  if (std::regex_match(s, bare) && classify_plain(s).kind == ConfigValue::Kind::String) return s;
  std::string out = "\"";
  for (char c : s) {
    const auto u = static_cast<unsigned char>(c);
    if (u < 0x20 || u == 0x7f) {
      // Control characters as \xNN: written raw, YAML drops or ends at them (a NUL ended the
      // string when read back; found by fuzz/fuzz_config_set).
      char esc[5];
      std::snprintf(esc, sizeof esc, "\\x%02x", u);
      out += esc;
      continue;
    }
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

[[noreturn]] void type_error(const std::string& key, const ConfigValue& from, const ConfigValue& target) {
  throw UsageError("config key '" + key + "' expects " + kind_name(target.kind) + ", got " +
                   kind_name(from.kind) + " '" + from.to_yaml() + "'");
}

}  // namespace

const char* kind_name(ConfigValue::Kind kind) {
  switch (kind) {
    case ConfigValue::Kind::Int: return "an integer";
    case ConfigValue::Kind::Float: return "a number";
    case ConfigValue::Kind::Bool: return "a bool (true/false)";
    case ConfigValue::Kind::String: return "a string";
    case ConfigValue::Kind::List: return "a list";
  }
  return "?";
}

ConfigValue ConfigValue::of_int(int64_t v) {
  ConfigValue out;
  out.kind = Kind::Int;
  out.int_value = v;
  out.string_value = std::to_string(v);
  return out;
}

ConfigValue ConfigValue::of_float(double v) {
  ConfigValue out;
  out.kind = Kind::Float;
  out.float_value = v;
  out.string_value = format_float(v);
  return out;
}

ConfigValue ConfigValue::of_bool(bool v) {
  ConfigValue out;
  out.kind = Kind::Bool;
  out.bool_value = v;
  out.string_value = v ? "true" : "false";
  return out;
}

ConfigValue ConfigValue::of_string(std::string v) {
  ConfigValue out;
  out.kind = Kind::String;
  out.string_value = std::move(v);
  return out;
}

ConfigValue ConfigValue::parse(const std::string& text) {
  try {
    const YAML::Node node = YAML::Load(text);
    if (node.IsScalar() || node.IsSequence()) return from_yaml(node, "");
  } catch (const YAML::Exception&) {
    // Not YAML (e.g. "a: b: c"): the text itself is the value.
  } catch (const UsageError&) {
  }
  return of_string(text);
}

ConfigValue ConfigValue::from_yaml(const YAML::Node& node, const std::string& key) {
  if (!node.IsDefined() || node.IsNull()) return of_string("");
  if (node.IsScalar()) {
    // yaml-cpp tags quoted scalars "!": they are strings whatever they look like.
    if (node.Tag() == "!") return of_string(node.Scalar());
    return classify_plain(node.Scalar());
  }
  if (node.IsSequence()) {
    ConfigValue out;
    out.kind = Kind::List;
    for (const auto& element : node) {
      if (!element.IsScalar()) throw UsageError("config key '" + key + "': lists may only hold scalars");
      out.list.push_back(from_yaml(element, key));
    }
    return out;
  }
  throw UsageError("config key '" + key + "': a value cannot be a mapping");
}

ConfigValue ConfigValue::convert_to(const ConfigValue& target, const std::string& key) const {
  switch (target.kind) {
    case Kind::String:
      if (kind == Kind::List) type_error(key, *this, target);
      return of_string(string_value);  // the text as written: "1e6" stays "1e6"
    case Kind::Int:
      if (kind == Kind::Int) return *this;
      if (kind == Kind::Float && is_integral(float_value)) return of_int(static_cast<int64_t>(float_value));
      type_error(key, *this, target);
    case Kind::Float:
      if (kind == Kind::Float) return *this;
      if (kind == Kind::Int) return of_float(static_cast<double>(int_value));
      type_error(key, *this, target);
    case Kind::Bool:
      if (kind == Kind::Bool) return *this;
      type_error(key, *this, target);
    case Kind::List: {
      if (kind != Kind::List) type_error(key, *this, target);
      if (target.list.empty()) return *this;
      ConfigValue out;
      out.kind = Kind::List;
      for (const auto& element : list) out.list.push_back(element.convert_to(target.list.front(), key));
      return out;
    }
  }
  type_error(key, *this, target);
}

std::string ConfigValue::to_yaml() const {
  switch (kind) {
    case Kind::Int: return std::to_string(int_value);
    case Kind::Float: return format_float(float_value);
    case Kind::Bool: return bool_value ? "true" : "false";
    case Kind::String: return format_string(string_value);
    case Kind::List: {
      std::string out = "[";
      for (size_t i = 0; i < list.size(); ++i) out += (i ? ", " : "") + list[i].to_yaml();
      return out + "]";
    }
  }
  return "";
}

bool ConfigValue::operator==(const ConfigValue& o) const {
  if (kind != o.kind) return false;
  switch (kind) {
    case Kind::Int: return int_value == o.int_value;
    case Kind::Float: return float_value == o.float_value || (std::isnan(float_value) && std::isnan(o.float_value));
    case Kind::Bool: return bool_value == o.bool_value;
    case Kind::String: return string_value == o.string_value;
    case Kind::List: return list == o.list;
  }
  return false;
}

}  // namespace hrssm
