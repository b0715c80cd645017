// `--set key=value` overrides: each input line is one assignment applied to the embedded
// defaults (Config::apply_override), and each value alone goes through ConfigValue::parse, whose
// to_yaml() must read back to an equal value.
#include <cstdlib>
#include <sstream>

#include "common/config.h"
#include "common/error.h"
#include "fuzz_util.h"

namespace {

void check_value_round_trip(const std::string& text) {
  const hrssm::ConfigValue v = hrssm::ConfigValue::parse(text);
  if (hrssm::ConfigValue::parse(v.to_yaml()) != v) std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  hrssm::Config config = hrssm::config_defaults();
  std::istringstream lines(hrssm::fuzz::as_text(data, size));
  for (std::string line; std::getline(lines, line);) {
    try {
      check_value_round_trip(line.substr(line.find('=') + 1));
      config.apply_override(line);
    } catch (const hrssm::UsageError&) {
    }
  }
  return 0;
}
