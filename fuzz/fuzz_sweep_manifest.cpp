// A sweep's sweep.json (sweep::read_manifest), read whenever a sweep is started again.
#include "common/error.h"
#include "fuzz_util.h"
#include "sweep/manifest.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  hrssm::fuzz::write_scratch(data, size, hrssm::sweep::kManifestFile);
  try {
    hrssm::sweep::Manifest m = hrssm::sweep::read_manifest(hrssm::fuzz::scratch_dir());
    for (const auto& r : m.runs) (void)r.run.label();
  } catch (const hrssm::UsageError&) {
  }
  return 0;
}
