// A sweep file (YAML, sweep::spec_from_yaml_file) and the grid it plans (sweep::plan_runs).
#include "common/error.h"
#include "fuzz_util.h"
#include "sweep/spec.h"

namespace {

// Cells of the grid; plan_runs is only run on small ones (a user may ask for a huge grid).
size_t grid_cells(const hrssm::sweep::SweepSpec& s) {
  size_t n = s.agents.size() * s.tasks.size() * s.seeds.size() * s.distractions.size();
  for (const auto& axis : s.vary) n *= axis.values.size();
  return n;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = hrssm::fuzz::write_scratch(data, size, "sweep.yaml");
  try {
    const hrssm::sweep::SweepSpec spec = hrssm::sweep::spec_from_yaml_file(path);
    if (grid_cells(spec) <= 256) (void)hrssm::sweep::plan_runs(spec);
  } catch (const hrssm::UsageError&) {
  }
  return 0;
}
