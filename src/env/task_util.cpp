#include "env/task_util.h"

#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace hrssm::env {

static const char* joint_name(const mjModel* m, int j) {
  const char* name = mj_id2name(m, mjOBJ_JOINT, j);
  return name ? name : "(unnamed)";
}

void randomize_limited_joints(const mjModel* m, mjData* d, Rng& rng) {
  for (int j = 0; j < m->njnt; ++j) {
    const int adr = m->jnt_qposadr[j];
    const bool limited = m->jnt_limited[j] != 0;
    const double lo = m->jnt_range[2 * j], hi = m->jnt_range[2 * j + 1];
    switch (m->jnt_type[j]) {
      case mjJNT_HINGE:
        d->qpos[adr] = limited ? rng.uniform(lo, hi) : rng.uniform(-M_PI, M_PI);
        break;
      case mjJNT_SLIDE:
        // An unlimited slide has no natural range; dm_control leaves it where it is.
        if (limited) d->qpos[adr] = rng.uniform(lo, hi);
        break;
      default:
        throw std::logic_error(std::string("randomize_limited_joints: ball/free joint '") +
                               joint_name(m, j) + "' is not supported");
    }
  }
}

std::string xml_numbers(const double* values, int n) {
  std::string s;
  char buf[32];
  for (int i = 0; i < n; ++i) {
    std::snprintf(buf, sizeof buf, "%.17g", values[i]);
    if (i) s += ' ';
    s += buf;
  }
  return s;
}

}  // namespace hrssm::env
