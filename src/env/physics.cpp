#include "env/physics.h"

#include <stdexcept>
#include <string>

namespace hrssm::env {

void Physics::forward_without_actuation() {
  const int saved = m->opt.disableflags;
  m->opt.disableflags |= mjDSBL_ACTUATION;
  mj_forward(m, d);
  m->opt.disableflags = saved;
}

void Physics::control_step(int n) {
  if (m->opt.integrator == mjINT_RK4) {
    for (int i = 0; i < n; ++i) mj_step(m, d);
  } else {
    mj_step2(m, d);
    for (int i = 1; i < n; ++i) mj_step(m, d);
  }
  mj_step1(m, d);
}

int element_id(const mjModel* m, mjtObj type, const char* name) {
  const int i = mj_name2id(m, type, name);
  if (i < 0) throw std::runtime_error(std::string("model has no element named '") + name + "'");
  return i;
}

}  // namespace hrssm::env
