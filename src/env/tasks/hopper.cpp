// Hopper: hopper_stand, hopper_hop.
//
// Implements docs/tasks.md §2.8 (model, reset, reward, observations incl. the log1p touch sensors)
// on the common facts 1.1-1.5, the stepping of 1.6 and the joint randomiser of 1.7
// (env/task_util). Both cameras sit in the world body with mode trackcom (whole-model CoM).
// Deviations: 2.2.2 exact capsule masses (torso 4.8284 kg ...), not the 2.0 approximation; reset
// draws come from hrssm::Rng, not numpy's MT19937.
#include <algorithm>
#include <cmath>
#include <memory>
#include <string>

#include "env/task.h"
#include "env/task_util.h"
#include "env/tolerance.h"

namespace hrssm::env {
namespace {

std::string hopper_mjcf(const VisualStyle& style) {
  return R"(<mujoco model="planar hopper">)" + common_assets_xml(style) + R"(
  <option timestep="0.005"/>
  <statistic extent="2" center="0 0 .5"/>
  <default>
    <default class="hopper">
      <joint type="hinge" axis="0 1 0" limited="true" damping=".05" armature=".2"/>
      <geom type="capsule" material="self"/>
      <site type="sphere" size="0.05" group="3"/>
    </default>
    <default class="free">
      <joint limited="false" damping="0" armature="0" stiffness="0"/>
    </default>
    <motor ctrlrange="-1 1" ctrllimited="true"/>
  </default>
  <worldbody>
    <camera name="cam0" pos="0 -2.8 0.8" euler="90 0 0" mode="trackcom"/>
    <camera name="back" pos="-2 -0.2 1.2" xyaxes="0.2 -1 0 0.5 0 2" mode="trackcom"/>
    <geom name="floor" type="plane" conaffinity="1" pos="48 0 0" size="50 1 .2" material="grid"/>
    <body name="torso" pos="0 0 1" childclass="hopper">
      <light name="top" pos="0 0 2" mode="trackcom"/>
      <joint name="rootx" class="free" type="slide" axis="1 0 0"/>
      <joint name="rootz" class="free" type="slide" axis="0 0 1"/>
      <joint name="rooty" class="free" type="hinge" axis="0 1 0"/>
      <geom name="torso" fromto="0 0 -.05 0 0 .2" size="0.0653"/>
      <geom name="nose" fromto=".08 0 .13 .15 0 .14" size="0.03"/>
      <body name="pelvis" pos="0 0 -.05">
        <joint name="waist" range="-30 30"/>
        <geom name="pelvis" fromto="0 0 0 0 0 -.15" size="0.065"/>
        <body name="thigh" pos="0 0 -.2">
          <joint name="hip" range="-170 10"/>
          <geom name="thigh" fromto="0 0 0 0 0 -.33" size="0.04"/>
          <body name="calf" pos="0 0 -.33">
            <joint name="knee" range="5 150"/>
            <geom name="calf" fromto="0 0 0 0 0 -.32" size="0.03"/>
            <body name="foot" pos="0 0 -.32">
              <joint name="ankle" range="-45 45"/>
              <geom name="foot" fromto="-.08 0 0 .17 0 0" size="0.04"/>
              <site name="touch_toe" pos=".17 0 0"/>
              <site name="touch_heel" pos="-.08 0 0"/>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
  <sensor>
    <subtreelinvel name="torso_subtreelinvel" body="torso"/>
    <touch name="touch_toe" site="touch_toe"/>
    <touch name="touch_heel" site="touch_heel"/>
  </sensor>
  <actuator>
    <motor name="waist" joint="waist" gear="30"/>
    <motor name="hip" joint="hip" gear="40"/>
    <motor name="knee" joint="knee" gear="30"/>
    <motor name="ankle" joint="ankle" gear="10"/>
  </actuator>
</mujoco>
)";
}

constexpr double kStandHeight = 0.6;
constexpr double kHopSpeed = 2.0;

class HopperTask : public Task {
 public:
  HopperTask(std::string name, bool hop) : name_(std::move(name)), hop_(hop) {}

  std::string name() const override { return name_; }
  std::string domain() const override { return "hopper"; }
  std::string mjcf(const VisualStyle& style) const override { return hopper_mjcf(style); }
  double control_timestep() const override { return 0.02; }
  TaskTraits traits() const override { return dmc_traits(std::nullopt, /*white_floor_domain=*/true); }

  void bind(const mjModel* m) override {
    torso_ = mj_name2id(m, mjOBJ_BODY, "torso");
    foot_ = mj_name2id(m, mjOBJ_BODY, "foot");
    velocity_sensor_ = mj_name2id(m, mjOBJ_SENSOR, "torso_subtreelinvel");
    toe_sensor_ = mj_name2id(m, mjOBJ_SENSOR, "touch_toe");
    heel_sensor_ = mj_name2id(m, mjOBJ_SENSOR, "touch_heel");
    if (std::min({torso_, foot_, velocity_sensor_, toe_sensor_, heel_sensor_}) < 0)
      throw std::runtime_error("hopper model lacks a body or sensor the task reads");
  }

  // Any pitch, hinges uniform in their ranges, torso at 1 m, at rest; no settling.
  void initialize_episode(Physics& p, Rng& rng) override { randomize_limited_joints(p.m, p.d, rng); }

  double reward(const Physics& p) const override {
    const double height = body_com_z(p, torso_) - body_com_z(p, foot_);  // CoMs (xipos), not origins
    const double standing = tolerance(height, kStandHeight, 2.0);
    if (hop_) {
      const double vx = sensor_data(p, velocity_sensor_)[0];
      return standing * tolerance(vx, kHopSpeed, kInf, kHopSpeed / 2, Sigmoid::Linear, 0.5);
    }
    double small_control = 0.0;
    for (int i = 0; i < p.m->nu; ++i)
      small_control += tolerance(p.d->ctrl[i], 0.0, 0.0, 1.0, Sigmoid::Quadratic, 0.0);
    small_control = (4.0 + small_control / p.m->nu) / 5.0;
    return standing * small_control;
  }

  // position = qpos[1:], velocity = qvel, touch = log1p([toe, heel]): 6 + 7 + 2 = 15.
  void observe(const Physics& p, std::vector<double>& out) const override {
    out.clear();
    append(out, p.d->qpos + 1, p.m->nq - 1);
    append(out, p.d->qvel, p.m->nv);
    out.push_back(std::log1p(sensor_data(p, toe_sensor_)[0]));
    out.push_back(std::log1p(sensor_data(p, heel_sensor_)[0]));
  }

 private:
  std::string name_;
  bool hop_;
  int torso_ = -1, foot_ = -1;
  int velocity_sensor_ = -1, toe_sensor_ = -1, heel_sensor_ = -1;
};

static TaskRegistration reg_stand("hopper_stand", [] { return std::unique_ptr<Task>(new HopperTask("hopper_stand", false)); });
static TaskRegistration reg_hop("hopper_hop", [] { return std::unique_ptr<Task>(new HopperTask("hopper_hop", true)); });

}  // namespace

void link_task_hopper() {}

}  // namespace hrssm::env
