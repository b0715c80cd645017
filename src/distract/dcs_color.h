// Distracting Control Suite colour distraction (docs/tasks.md §5c "Colour").
//
// The rgb of every material (all rows of m->mat_rgba, grid included: it tints the floor
// texture) is drawn uniformly within +-s of its original value (clipped to [0, 1]) at every
// reset, then follows a clipped Gaussian random walk (std 0.03 s) on every 2nd control step.
// Alpha is never touched. The originals are captured per compiled model.
#pragma once

#include <vector>

#include "common/rng.h"
#include "env/visual_hook.h"

namespace hrssm::distract {

class DcsColorHook : public env::VisualHook {
 public:
  DcsColorHook(double difficulty, uint64_t seed);

  void reseed(uint64_t seed) override { rng_.reseed(seed); }
  void on_reset(env::Physics& p) override;
  void on_control_step(env::Physics& p, int count) override;

  const std::vector<double>& lo() const { return lo_; }
  const std::vector<double>& hi() const { return hi_; }

 private:
  void capture(const mjModel* m);

  double scale_;
  Rng rng_;
  const mjModel* bound_ = nullptr;
  std::vector<double> lo_, hi_;  // per material, rgb (3 per row)
};

}  // namespace hrssm::distract
