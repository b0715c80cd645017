#include "distract/dcs_color.h"

#include <algorithm>

namespace hrssm::distract {

DcsColorHook::DcsColorHook(double difficulty, uint64_t seed) : scale_(difficulty), rng_(seed) {}

void DcsColorHook::capture(const mjModel* m) {
  bound_ = m;
  lo_.resize(3 * m->nmat);
  hi_.resize(3 * m->nmat);
  for (int i = 0; i < m->nmat; ++i)
    for (int c = 0; c < 3; ++c) {
      const double orig = m->mat_rgba[4 * i + c];
      lo_[3 * i + c] = std::clamp(orig - scale_, 0.0, 1.0);
      hi_[3 * i + c] = std::clamp(orig + scale_, 0.0, 1.0);
    }
}

void DcsColorHook::on_reset(env::Physics& p) {
  if (p.m != bound_) capture(p.m);
  for (int i = 0; i < p.m->nmat; ++i)
    for (int c = 0; c < 3; ++c) {
      const int k = 3 * i + c;
      p.m->mat_rgba[4 * i + c] = static_cast<float>(lo_[k] + rng_.uniform() * (hi_[k] - lo_[k]));
    }
}

void DcsColorHook::on_control_step(env::Physics& p, int count) {
  if (count % 2 != 0 || p.m != bound_) return;
  const double std = 0.03 * scale_;
  for (int i = 0; i < p.m->nmat; ++i)
    for (int c = 0; c < 3; ++c) {
      const int k = 3 * i + c;
      float& v = p.m->mat_rgba[4 * i + c];
      v = static_cast<float>(std::clamp(v + rng_.normal() * std, lo_[k], hi_[k]));
    }
}

}  // namespace hrssm::distract
