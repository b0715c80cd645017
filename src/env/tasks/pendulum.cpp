// Pendulum domain: pendulum_swingup.
//
// Implements docs/tasks.md:
//   1.1-1.5  shared visual/asset block (common_assets_xml), explicit ctrllimited;
//   2 table  timestep 0.02, Euler, control timestep = timestep (1 substep), 1000 control steps;
//   2.7      model (floor, pole body with massless base cylinder and capsule and the 1 kg sphere,
//            hinge about y with damping 0.1), light, cameras "fixed" (id 0) and "lookat",
//            init hinge ~ U(-pi, pi), sparse reward pole zz >= cos(8 deg), observations
//            [pole zz, pole xz, qvel].
// Deviations: <statistic extent="1.35" center="0 0 0.475"> is written explicitly (the 2.2.2
// automatic value as the spec gives it). All mass is in the sphere, so masses and inertias are
// the same in every MuJoCo version.
#include <cmath>
#include <memory>
#include <string>

#include "env/task.h"
#include "env/task_util.h"
#include "env/tolerance.h"

namespace hrssm::env {
namespace {

std::string pendulum_mjcf(const VisualStyle& style) {
  return std::string(R"(<mujoco model="pendulum">
  <option timestep="0.02">
    <flag contact="disable" energy="enable"/>
  </option>
  <statistic extent="1.35" center="0 0 0.475"/>
)") + common_assets_xml(style) +
         R"(
  <worldbody>
    <light name="light" pos="0 0 2"/>
    <geom name="floor" type="plane" size="2 2 0.2" material="grid"/>
    <camera name="fixed" pos="0 -1.5 2" xyaxes="1 0 0 0 1 1"/>
    <camera name="lookat" mode="targetbodycom" target="pole" pos="0 -2 1"/>
    <body name="pole" pos="0 0 0.6">
      <joint name="hinge" type="hinge" axis="0 1 0" damping="0.1"/>
      <geom name="base" type="cylinder" fromto="0 -0.03 0 0 0.03 0" size="0.021" mass="0"
            material="decoration"/>
      <geom name="pole" type="capsule" fromto="0 0 0 0 0 0.5" size="0.02" mass="0" material="self"/>
      <geom name="mass" type="sphere" pos="0 0 0.5" size="0.05" mass="1" material="effector"/>
    </body>
  </worldbody>
  <actuator>
    <motor name="torque" joint="hinge" gear="1" ctrllimited="true" ctrlrange="-1 1"/>
  </actuator>
</mujoco>
)";
}

// The pole counts as upright within 8 degrees of vertical.
const double kCosineBound = std::cos(8.0 * M_PI / 180.0);

class PendulumSwingup : public Task {
 public:
  std::string name() const override { return "pendulum_swingup"; }
  std::string domain() const override { return "pendulum"; }
  std::string mjcf(const VisualStyle& style) const override { return pendulum_mjcf(style); }
  double control_timestep() const override { return 0.02; }

  void bind(const mjModel* m) override {
    hinge_qpos_ = m->jnt_qposadr[element_id(m, mjOBJ_JOINT, "hinge")];
    pole_ = element_id(m, mjOBJ_BODY, "pole");
  }

  void initialize_episode(Physics& p, Rng& rng) override {
    p.d->qpos[hinge_qpos_] = rng.uniform(-M_PI, M_PI);
  }

  double reward(const Physics& p) const override {
    return tolerance(body_xmat(p, pole_, 2, 2), kCosineBound, 1.0);
  }

  void observe(const Physics& p, std::vector<double>& out) const override {
    out.clear();
    out.push_back(body_xmat(p, pole_, 2, 2));  // orientation: zz, xz
    out.push_back(body_xmat(p, pole_, 0, 2));
    append(out, p.d->qvel, p.m->nv);           // velocity
  }

 private:
  int hinge_qpos_ = 0, pole_ = 1;
};

}  // namespace

static TaskRegistration reg_pendulum_swingup("pendulum_swingup",
                                             [] { return std::unique_ptr<Task>(new PendulumSwingup()); });

void link_task_pendulum() {}

}  // namespace hrssm::env
