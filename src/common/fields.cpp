#include "common/fields.h"

#include <map>

namespace hrssm::fields {
namespace {

// Reads each field from its block (ConfigBlock, so the block can check that nothing is left over).
class Reader : public Visitor {
 public:
  explicit Reader(const Config& config) : config_(config) {}

  void block(const std::string& name) override {
    current_ = name;
    if (!name.empty() && !blocks_.count(name)) blocks_.emplace(name, ConfigBlock(config_, name));
  }
  void field(const std::string& key, int& value) override { get(key, value); }
  void field(const std::string& key, int64_t& value) override { get(key, value); }
  void field(const std::string& key, double& value) override { get(key, value); }
  void field(const std::string& key, bool& value) override { get(key, value); }
  void field(const std::string& key, std::string& value) override { get(key, value); }
  void field(const std::string& key, std::vector<std::string>& value) override { get(key, value); }
  void field(const std::string& key, std::vector<double>& value) override { get(key, value); }

  void expect_all_read() const {
    for (const auto& entry : blocks_) entry.second.expect_all_read();
  }

 private:
  template <class T>
  void get(const std::string& key, T& value) {
    value = current_.empty() ? config_.get<T>(key) : blocks_.at(current_).get<T>(key);
  }

  const Config& config_;
  std::string current_;
  std::map<std::string, ConfigBlock> blocks_;
};

// Collects ("block.key", value) pairs.
class Collector : public Visitor {
 public:
  void block(const std::string& name) override { prefix_ = name.empty() ? "" : name + "."; }
  void field(const std::string& key, int& value) override { add(key, ConfigValue::of_int(value)); }
  void field(const std::string& key, int64_t& value) override { add(key, ConfigValue::of_int(value)); }
  void field(const std::string& key, double& value) override { add(key, ConfigValue::of_float(value)); }
  void field(const std::string& key, bool& value) override { add(key, ConfigValue::of_bool(value)); }
  void field(const std::string& key, std::string& value) override { add(key, ConfigValue::of_string(value)); }
  void field(const std::string& key, std::vector<std::string>& value) override {
    ConfigValue list;
    list.kind = ConfigValue::Kind::List;
    for (const std::string& item : value) list.list.push_back(ConfigValue::of_string(item));
    add(key, list);
  }
  void field(const std::string& key, std::vector<double>& value) override {
    ConfigValue list;
    list.kind = ConfigValue::Kind::List;
    for (double item : value) list.list.push_back(ConfigValue::of_float(item));
    add(key, list);
  }

  std::vector<std::pair<std::string, ConfigValue>> pairs;

 private:
  void add(const std::string& key, ConfigValue value) { pairs.emplace_back(prefix_ + key, std::move(value)); }
  std::string prefix_;
};

}  // namespace

void read_fields(const Config& config, const VisitAll& visit_all, bool check_blocks) {
  Reader reader(config);
  visit_all(reader);
  if (check_blocks) reader.expect_all_read();
}

std::vector<std::pair<std::string, ConfigValue>> field_values(const VisitAll& visit_all) {
  Collector collector;
  visit_all(collector);
  return collector.pairs;
}

}  // namespace hrssm::fields
