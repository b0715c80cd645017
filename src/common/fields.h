// Each options struct names its config keys once: a visit function lists the struct's
// (key, field) pairs, and reading from a Config, the unknown-key check, the embedded defaults and
// writing back are derived from it (in the spirit of DreamerV3's `nets.RSSM(**config.rssm)`).
//
//   struct HeadOptions {
//     int64_t in = 1536;           // not a config key: filled by the model
//     int64_t layers{}, units{};   // heads.layers, heads.units: no default here ...
//     HeadOptions();               // ... configs/configs.yaml's is the one
//   };
//   void visit(fields::Visitor& v, HeadOptions& o);
//   // heads.cpp:
//   void visit(fields::Visitor& v, HeadOptions& o) {
//     v.block("heads");
//     HRSSM_FIELD(v, o, layers);   // key "layers" = the member's name
//     HRSSM_FIELD(v, o, units);
//   }
//   HeadOptions::HeadOptions() { fields::load_defaults(*this); }  // visit declared before
//   HeadOptions h = fields::read<HeadOptions>(config);  // every heads.* key, none left over
//
// A visit function may name several blocks (v.block before each group; "" = top-level keys)
// and call the visit functions of member structs. A field whose module spells it differently
// from its key is listed with the key written out: v.field("size", o.capacity) (replay.size).
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "common/config.h"

// The (key, field) pair of a member whose name is its key.
#define HRSSM_FIELD(visitor, object, member) (visitor).field(#member, (object).member)

namespace hrssm::fields {

// What a visit function calls: block() names the block of the fields after it, field() one
// (key relative to that block, field) pair.
class Visitor {
 public:
  virtual ~Visitor() = default;
  virtual void block(const std::string& name) = 0;
  virtual void field(const std::string& key, int& value) = 0;
  virtual void field(const std::string& key, int64_t& value) = 0;
  virtual void field(const std::string& key, double& value) = 0;
  virtual void field(const std::string& key, bool& value) = 0;
  virtual void field(const std::string& key, std::string& value) = 0;
  virtual void field(const std::string& key, std::vector<std::string>& value) = 0;
  virtual void field(const std::string& key, std::vector<double>& value) = 0;
};

// Calls the visit function of one object with a visitor.
using VisitAll = std::function<void(Visitor&)>;

// Sets every field `visit_all` names from `config`. With check_blocks, each block named must
// have no key that the visit leaves unread (std::logic_error naming block.key).
void read_fields(const Config& config, const VisitAll& visit_all, bool check_blocks);
// The fields as ("block.key", value) in visit order.
std::vector<std::pair<std::string, ConfigValue>> field_values(const VisitAll& visit_all);

// `object` from its blocks of `config`; a block key without a field is a std::logic_error, a
// field without a key a UsageError (Config::get), a value of the wrong type a UsageError.
template <class T>
void read(const Config& config, T& object) {
  read_fields(config, [&object](Visitor& v) { visit(v, object); }, /*check_blocks=*/true);
}
template <class T>
T read(const Config& config) {
  T object;
  read(config, object);
  return object;
}

// The embedded defaults (config_defaults()) into `object`; its visit may cover part of a block.
template <class T>
void load_defaults(T& object) {
  read_fields(config_defaults(), [&object](Visitor& v) { visit(v, object); }, /*check_blocks=*/false);
}

// ("block.key", value) of every field of `object`, in visit order.
template <class T>
std::vector<std::pair<std::string, ConfigValue>> values(const T& object) {
  T copy = object;  // visit functions take a mutable object; writing never changes it
  return field_values([&copy](Visitor& v) { visit(v, copy); });
}

// Writes every field of `object` into `config` (Config::set_value: keys and types checked).
template <class T>
void write(const T& object, Config& config) {
  for (const auto& [key, value] : values(object)) config.set_value(key, value);
}

}  // namespace hrssm::fields
