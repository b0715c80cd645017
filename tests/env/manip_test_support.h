// Helpers of the manipulation task tests (lift_cube, turn_faucet): physics-only envs, direct
// access to the Panda controller and hand-set robot states.
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "env/env.h"
#include "env/manip/manip_task.h"

namespace hrssm::env::manip_test {

inline std::unique_ptr<Env> make_manip_env(const std::string& task, uint64_t seed = 1) {
  EnvConfig c;
  c.render = false;
  c.action_repeat = 1;
  return std::make_unique<Env>(make_task(task), c, seed);
}

inline const manip::ManipTask& manip_task(const Env& e) {
  return dynamic_cast<const manip::ManipTask&>(e.task());
}

inline std::array<double, 3> tcp(const Env& e) {
  const double* p = manip_task(e).tcp_pos(e.physics());
  return {p[0], p[1], p[2]};
}

inline double dist(const std::array<double, 3>& a, const std::array<double, 3>& b) {
  return std::sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) + (a[2] - b[2]) * (a[2] - b[2]));
}

// Writes the 9 robot joint positions (zero velocity) and recomputes the state.
inline void set_robot_qpos(Env& e, const std::array<double, 9>& q) {
  Physics& p = e.physics();
  const auto& c = manip_task(e).panda_controller();
  for (int i = 0; i < 9; ++i) {
    p.d->qpos[c.qpos_adr(i)] = q[i];
    p.d->qvel[c.dof_adr(i)] = 0.0;
    p.d->ctrl[i] = q[i];
  }
  mj_forward(p.m, p.d);
}

}  // namespace hrssm::env::manip_test
