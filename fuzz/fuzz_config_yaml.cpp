// A run's config.yaml (Config::from_yaml_text, what resume and `hrssm report` read), and its
// documented round trip: to_yaml() of what was read reads back to an equal Config.
#include <cstdlib>

#include "common/config.h"
#include "common/error.h"
#include "fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using hrssm::Config;
  Config config;
  try {
    config = Config::from_yaml_text(hrssm::fuzz::as_text(data, size));
  } catch (const hrssm::UsageError&) {
    return 0;
  }
  if (Config::from_yaml_text(config.to_yaml()) != config) std::abort();  // round trip broken
  return 0;
}
