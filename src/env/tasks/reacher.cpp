// Reacher domain: reacher_easy.
//
// Implements docs/tasks.md:
//   1.1-1.5  shared visual/asset block (common_assets_xml), explicit limited/ctrllimited;
//   1.7      joint randomiser at reset (shared helper randomize_limited_joints);
//   2 table  timestep 0.02, Euler, control timestep = timestep (1 substep), 1000 control steps;
//   2.4      model (ground, four inward-facing wall planes, root cylinder, arm -> hand -> finger
//            chain with shoulder unlimited and wrist limited to +-160 deg, world target sphere),
//            joint damping 0.01, motors gear 0.05, light, cameras "fixed" (id 0) and "hand";
//            easy init (target radius 0.05, joint randomiser, target at angle U(0, 2pi) and
//            distance U(0.05, 0.2) written into geom_pos), sparse reward dist <= target + finger
//            radius, observations [qpos(2), target_xy - finger_xy, qvel(2)].
// reset_info(): {"target_pos": [x, y, z] of the target geom, "target_size": its radius}.
// Deviations: <statistic extent="0.66" center="0 0 0.01"> written explicitly (the spec's 2.2.2
// automatic values). The wall geoms are named wall_x, wall_y, wall_neg_x, wall_neg_y (the spec
// does not name them). Capsule masses are 2.2.2's exact ones.
#include <cmath>
#include <memory>
#include <string>

#include "env/task.h"
#include "env/task_util.h"
#include "env/tolerance.h"

namespace hrssm::env {
namespace {

std::string reacher_mjcf(const VisualStyle& style) {
  return std::string(R"(<mujoco model="two-link planar reacher">
  <option timestep="0.02">
    <flag contact="disable"/>
  </option>
  <statistic extent="0.66" center="0 0 0.01"/>
)") + common_assets_xml(style) +
         R"(
  <default>
    <joint type="hinge" axis="0 0 1" damping="0.01"/>
    <motor gear="0.05" ctrllimited="true" ctrlrange="-1 1"/>
  </default>
  <worldbody>
    <light name="light" pos="0 0 1"/>
    <camera name="fixed" pos="0 0 0.75" quat="1 0 0 0"/>
    <geom name="ground" type="plane" pos="0 0 0" size="0.3 0.3 10" material="grid"/>
    <geom name="wall_x" type="plane" pos="-0.3 0 0.02" zaxis="1 0 0" size="0.02 0.3 0.02"
          material="decoration"/>
    <geom name="wall_y" type="plane" pos="0 -0.3 0.02" zaxis="0 1 0" size="0.3 0.02 0.02"
          material="decoration"/>
    <geom name="wall_neg_x" type="plane" pos="0.3 0 0.02" zaxis="-1 0 0" size="0.02 0.3 0.02"
          material="decoration"/>
    <geom name="wall_neg_y" type="plane" pos="0 0.3 0.02" zaxis="0 -1 0" size="0.3 0.02 0.02"
          material="decoration"/>
    <geom name="root" type="cylinder" fromto="0 0 0 0 0 0.02" size="0.011" material="decoration"/>
    <body name="arm" pos="0 0 0.01">
      <geom name="arm" type="capsule" fromto="0 0 0 0.12 0 0" size="0.01" material="self"/>
      <joint name="shoulder"/>
      <body name="hand" pos="0.12 0 0">
        <geom name="hand" type="capsule" fromto="0 0 0 0.1 0 0" size="0.01" material="self"/>
        <joint name="wrist" limited="true" range="-160 160"/>
        <body name="finger" pos="0.12 0 0">
          <camera name="hand" pos="0 0 0.2" mode="track"/>
          <geom name="finger" type="sphere" size="0.01" material="effector"/>
        </body>
      </body>
    </body>
    <geom name="target" type="sphere" pos="0 0 0.01" size="0.05" material="target"/>
  </worldbody>
  <actuator>
    <motor name="shoulder" joint="shoulder"/>
    <motor name="wrist" joint="wrist"/>
  </actuator>
</mujoco>
)";
}

class ReacherEasy : public Task {
 public:
  std::string name() const override { return "reacher_easy"; }
  std::string domain() const override { return "reacher"; }
  // DCS hides the floor and lets the camera walk over the whole sphere.
  TaskTraits traits() const override { return dmc_traits(DcsTraits{0.0, false}); }
  std::string mjcf(const VisualStyle& style) const override { return reacher_mjcf(style); }
  double control_timestep() const override { return 0.02; }

  void bind(const mjModel* m) override {
    target_ = element_id(m, mjOBJ_GEOM, "target");
    finger_ = element_id(m, mjOBJ_GEOM, "finger");
  }

  void initialize_episode(Physics& p, Rng& rng) override {
    p.m->geom_size[3 * target_] = kTargetSize;
    randomize_limited_joints(p.m, p.d, rng);
    const double angle = rng.uniform(0.0, 2.0 * M_PI);
    const double radius = rng.uniform(0.05, 0.20);
    // dm_control's convention: x from the sine, y from the cosine. z stays at 0.01.
    p.m->geom_pos[3 * target_ + 0] = radius * std::sin(angle);
    p.m->geom_pos[3 * target_ + 1] = radius * std::cos(angle);
  }

  double reward(const Physics& p) const override {
    const double radii = p.m->geom_size[3 * target_] + p.m->geom_size[3 * finger_];
    return tolerance(finger_to_target_distance(p), 0.0, radii);
  }

  void observe(const Physics& p, std::vector<double>& out) const override {
    out.clear();
    append(out, p.d->qpos, p.m->nq);  // position
    double to_target[2];
    finger_to_target(p, to_target);
    append(out, to_target, 2);        // to_target (world frame)
    append(out, p.d->qvel, p.m->nv);  // velocity
  }

  nlohmann::json reset_info(const Physics& p) const override {
    const double* pos = p.m->geom_pos + 3 * target_;
    return {{"target_pos", {pos[0], pos[1], pos[2]}}, {"target_size", p.m->geom_size[3 * target_]}};
  }

 private:
  static constexpr double kTargetSize = 0.05;  // easy; hard would be 0.015

  void finger_to_target(const Physics& p, double out[2]) const {
    const double* target = p.d->geom_xpos + 3 * target_;
    const double* finger = p.d->geom_xpos + 3 * finger_;
    out[0] = target[0] - finger[0];
    out[1] = target[1] - finger[1];
  }
  double finger_to_target_distance(const Physics& p) const {
    double v[2];
    finger_to_target(p, v);
    return std::hypot(v[0], v[1]);
  }

  int target_ = 0, finger_ = 0;
};

}  // namespace

static TaskRegistration reg_reacher_easy("reacher_easy", [] { return std::unique_ptr<Task>(new ReacherEasy()); });

void link_task_reacher() {}

}  // namespace hrssm::env
