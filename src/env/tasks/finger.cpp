// Finger domain: finger_spin.
//
// Implements docs/tasks.md:
//   1.1-1.5  shared visual/asset block (common_assets_xml), explicit limited/ctrllimited;
//   1.7      joint randomiser at reset (shared helper randomize_limited_joints);
//   2 table  timestep 0.01, Euler, control timestep 0.02 (2 substeps), 1000 control steps;
//   2.5      options (elliptic cone, 200 iterations, gravity off), defaults (geom solimp/solref,
//            joints about -y, class "finger" with damping 2.5 and hidden ellipsoid touch sites),
//            proximal (ref -90 deg) -> distal links, the spinner with its two caps and frictionloss,
//            world site "target", motors gear 30/15, the 12 sensors in the spec's order,
//            the directional light, cameras "cam0" (id 0) and "cam1";
//            spin init (alpha 0 for sites target and tip, spinner damping 0.03, joint randomiser
//            repeated until there is no contact), sparse reward hinge velocity <= -15 rad/s,
//            observations [proximal, distal, tip-spinner (x, z), 3 joint velocities,
//            log1p(touchtop, touchbottom)].
// Deviations: <statistic extent="0.665" center="0.0175 0 0.235"> written explicitly (the spec's
// 2.2.2 automatic values). Capsule masses are 2.2.2's exact ones. dm_control raises after 1000
// contact-free attempts; so do we (std::runtime_error).
#include <cmath>
#include <memory>
#include <stdexcept>
#include <string>

#include "env/task.h"
#include "env/task_util.h"
#include "env/tolerance.h"

namespace hrssm::env {
namespace {

std::string finger_mjcf(const VisualStyle& style) {
  return std::string(R"(<mujoco model="finger">
  <option timestep="0.01" cone="elliptic" iterations="200">
    <flag gravity="disable"/>
  </option>
  <statistic extent="0.665" center="0.0175 0 0.235"/>
)") + common_assets_xml(style) +
         R"(
  <default>
    <geom solimp="0 0.9 0.01" solref="0.02 1"/>
    <joint type="hinge" axis="0 -1 0"/>
    <motor ctrllimited="true" ctrlrange="-1 1"/>
    <default class="finger">
      <joint damping="2.5" limited="true"/>
      <site type="ellipsoid" size="0.025 0.03 0.025" material="site" group="3"/>
    </default>
  </default>
  <worldbody>
    <light name="light" directional="true" pos="0 0 2" dir="0 0 -1" diffuse="0.6 0.6 0.6"
           specular="0.3 0.3 0.3"/>
    <geom name="ground" type="plane" pos="0 0 0" size="0.6 0.2 10" material="grid"/>
    <camera name="cam0" pos="0 -1 0.8" xyaxes="1 0 0 0 1 2"/>
    <camera name="cam1" pos="0 -1 0.4" xyaxes="1 0 0 0 0 1"/>
    <body name="proximal" pos="-0.2 0 0.4" childclass="finger">
      <geom name="proximal_decoration" type="cylinder" fromto="0 -0.033 0 0 0.033 0" size="0.034"
            material="decoration"/>
      <joint name="proximal" range="-110 110" ref="-90"/>
      <geom name="proximal" type="capsule" fromto="0 0 0 0 0 -0.17" size="0.03" material="self"/>
      <body name="distal" pos="0 0 -0.18">
        <joint name="distal" range="-110 110"/>
        <geom name="distal" type="capsule" fromto="0 0 0 0 0 -0.16" size="0.028" material="self"
              contype="0" conaffinity="0"/>
        <geom name="fingertip" type="capsule" fromto="0 0 -0.13 0 0 -0.161" size="0.03"
              material="effector"/>
        <site name="touchtop" pos="0.01 0 -0.17"/>
        <site name="touchbottom" pos="-0.01 0 -0.17"/>
      </body>
    </body>
    <body name="spinner" pos="0.2 0 0.4">
      <joint name="hinge" damping="0.5" frictionloss="0.1"/>
      <geom name="cap1" type="capsule" pos="0.02 0 0" size="0.04 0.09" material="self"/>
      <geom name="cap2" type="capsule" pos="-0.02 0 0" size="0.04 0.09" material="self"/>
      <site name="tip" type="sphere" pos="0 0 0.13" size="0.02" material="target"/>
      <geom name="spinner_decoration" type="cylinder" fromto="0 -0.045 0 0 0.045 0" size="0.02"
            material="decoration"/>
    </body>
    <site name="target" type="sphere" pos="0 0 0.4" size="0.03" material="target"/>
  </worldbody>
  <actuator>
    <motor name="proximal" joint="proximal" gear="30"/>
    <motor name="distal" joint="distal" gear="15"/>
  </actuator>
  <sensor>
    <jointpos name="proximal" joint="proximal"/>
    <jointpos name="distal" joint="distal"/>
    <jointvel name="proximal_velocity" joint="proximal"/>
    <jointvel name="distal_velocity" joint="distal"/>
    <jointvel name="hinge_velocity" joint="hinge"/>
    <framepos name="tip" objtype="site" objname="tip"/>
    <framepos name="target" objtype="site" objname="target"/>
    <framepos name="spinner" objtype="xbody" objname="spinner"/>
    <touch name="touchtop" site="touchtop"/>
    <touch name="touchbottom" site="touchbottom"/>
    <framepos name="touchtop_pos" objtype="site" objname="touchtop"/>
    <framepos name="touchbottom_pos" objtype="site" objname="touchbottom"/>
  </sensor>
</mujoco>
)";
}

constexpr double kSpinVelocity = 15.0;    // rad/s, the spinner must turn at least this fast (negative sense)
constexpr double kSpinnerDamping = 0.03;  // the spin task's spinner damping
constexpr int kMaxResetAttempts = 1000;

class FingerSpin : public Task {
 public:
  std::string name() const override { return "finger_spin"; }
  std::string domain() const override { return "finger"; }
  TaskTraits traits() const override { return dmc_traits(DcsTraits{0.3, true}); }
  std::string mjcf(const VisualStyle& style) const override { return finger_mjcf(style); }
  double control_timestep() const override { return 0.02; }

  void bind(const mjModel* m) override {
    auto sensor = [&](const char* name) { return m->sensor_adr[element_id(m, mjOBJ_SENSOR, name)]; };
    proximal_ = sensor("proximal");
    distal_ = sensor("distal");
    proximal_vel_ = sensor("proximal_velocity");
    distal_vel_ = sensor("distal_velocity");
    hinge_vel_ = sensor("hinge_velocity");
    tip_ = sensor("tip");
    spinner_ = sensor("spinner");
    touchtop_ = sensor("touchtop");
    touchbottom_ = sensor("touchbottom");
    target_site_ = element_id(m, mjOBJ_SITE, "target");
    tip_site_ = element_id(m, mjOBJ_SITE, "tip");
    hinge_dof_ = m->jnt_dofadr[element_id(m, mjOBJ_JOINT, "hinge")];
  }

  void initialize_episode(Physics& p, Rng& rng) override {
    p.m->site_rgba[4 * target_site_ + 3] = 0.0f;
    p.m->site_rgba[4 * tip_site_ + 3] = 0.0f;
    p.m->dof_damping[hinge_dof_] = kSpinnerDamping;
    set_random_contact_free_angles(p, rng);
  }

  double reward(const Physics& p) const override {
    return hinge_velocity(p) <= -kSpinVelocity ? 1.0 : 0.0;
  }

  void observe(const Physics& p, std::vector<double>& out) const override {
    const double* s = p.d->sensordata;
    out.clear();
    // position: finger joint angles, then the tip relative to the spinner centre in (x, z).
    out.push_back(s[proximal_]);
    out.push_back(s[distal_]);
    out.push_back(s[tip_ + 0] - s[spinner_ + 0]);
    out.push_back(s[tip_ + 2] - s[spinner_ + 2]);
    // velocity
    out.push_back(s[proximal_vel_]);
    out.push_back(s[distal_vel_]);
    out.push_back(s[hinge_vel_]);
    // touch
    out.push_back(std::log1p(s[touchtop_]));
    out.push_back(std::log1p(s[touchbottom_]));
  }

 private:
  double hinge_velocity(const Physics& p) const { return p.d->sensordata[hinge_vel_]; }

  // dm_control's _set_random_joint_angles: redraw until the finger and spinner do not touch.
  static void set_random_contact_free_angles(Physics& p, Rng& rng) {
    for (int attempt = 0; attempt < kMaxResetAttempts; ++attempt) {
      randomize_limited_joints(p.m, p.d, rng);
      p.forward_without_actuation();
      if (p.d->ncon == 0) return;
    }
    throw std::runtime_error("finger_spin: no contact-free initial state in 1000 attempts");
  }

  int proximal_ = 0, distal_ = 0, proximal_vel_ = 0, distal_vel_ = 0, hinge_vel_ = 0;
  int tip_ = 0, spinner_ = 0, touchtop_ = 0, touchbottom_ = 0;
  int target_site_ = 0, tip_site_ = 0, hinge_dof_ = 0;
};

}  // namespace

static TaskRegistration reg_finger_spin("finger_spin", [] { return std::unique_ptr<Task>(new FingerSpin()); });

void link_task_finger() {}

}  // namespace hrssm::env
