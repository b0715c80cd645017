// A run's metrics.jsonl, read by `hrssm report` (report::read_metrics) and by the sweep's
// progress lines (sweep::last_logged_frames).
#include "common/error.h"
#include "common/run_dir.h"
#include "fuzz_util.h"
#include "report/run_data.h"
#include "sweep/manifest.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = hrssm::fuzz::write_scratch(data, size, hrssm::kRunMetricsFile);
  try {
    (void)hrssm::report::read_metrics(path);
  } catch (const hrssm::UsageError&) {
  }
  try {
    (void)hrssm::sweep::last_logged_frames(hrssm::fuzz::scratch_dir());
  } catch (const hrssm::UsageError&) {
  }
  return 0;
}
