// Physics: the model/data pair of one environment plus the stepping rules of dm_control.
#pragma once

#include <mujoco/mujoco.h>

namespace hrssm::env {

struct Physics {
  mjModel* m = nullptr;  // owned by the Env; tasks may edit per-episode fields (geom_pos, ...)
  mjData* d = nullptr;

  // mj_forward with actuation disabled (dm_control's reset-time forward).
  void forward_without_actuation();
  // One control step of n substeps in dm_control's legacy order:
  // Euler: mj_step2, mj_step x (n-1), mj_step1. RK4: mj_step x n, then mj_step1.
  // Afterwards position/velocity quantities match the new qpos/qvel.
  void control_step(int n_sub_steps);
};

// The id of model element `name` of `type`; std::runtime_error naming it when the model has none.
int element_id(const mjModel* m, mjtObj type, const char* name);

}  // namespace hrssm::env
