// Rendering fixtures for the distraction tests: a distracted env next to a clean one.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "common/rng.h"
#include "distract/spec.h"
#include "env/env.h"

namespace hrssm::distract::testing {

inline env::EnvConfig render_config(bool segmentation = true) {
  env::EnvConfig cfg;
  cfg.width = 64;
  cfg.height = 64;
  cfg.segmentation = segmentation;
  return cfg;
}

inline std::unique_ptr<env::Env> distracted_env(const std::string& task, const DistractionSpec& spec,
                                                uint64_t seed, env::EnvConfig cfg = render_config()) {
  auto e = std::make_unique<env::Env>(env::make_task(task), cfg, seed);
  e->set_hook(make_distraction(spec, e->task(), seed));
  return e;
}

// A fixed pseudo-random action sequence.
inline std::vector<std::vector<float>> actions(int dim, int steps, uint64_t seed) {
  Rng rng(seed);
  std::vector<std::vector<float>> out(steps, std::vector<float>(dim));
  for (auto& a : out)
    for (float& x : a) x = static_cast<float>(rng.uniform(-1, 1));
  return out;
}

inline double fraction_changed(const std::vector<uint8_t>& a, const std::vector<uint8_t>& b,
                               const std::vector<uint8_t>& mask, bool where) {
  int changed = 0, total = 0;
  for (size_t i = 0; i < mask.size(); ++i) {
    if (static_cast<bool>(mask[i]) != where) continue;
    ++total;
    changed += a[3 * i] != b[3 * i] || a[3 * i + 1] != b[3 * i + 1] || a[3 * i + 2] != b[3 * i + 2];
  }
  return total ? static_cast<double>(changed) / total : 0.0;
}

}  // namespace hrssm::distract::testing
