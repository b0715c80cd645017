// Half cheetah: cheetah_run.
//
// Implements docs/tasks.md §2.2 (model with settotalmass 14, reset with the 200-step settle, reward,
// observations) on the common facts 1.1-1.5 and the stepping of 1.6 (Physics::control_step).
// Leg and head capsules are written from centre, euler angle and half-length as 2.2 recommends.
// Deviations: 2.2.2 exact capsule masses (scaled to 14 kg), not the 2.0 approximation; reset draws
// come from hrssm::Rng, not numpy's MT19937.
#include <memory>
#include <string>

#include "env/task.h"
#include "env/task_util.h"
#include "env/tolerance.h"

namespace hrssm::env {
namespace {

std::string cheetah_mjcf(const VisualStyle& style) {
  return R"(<mujoco model="cheetah">)" + common_assets_xml(style) + R"(
  <compiler settotalmass="14"/>
  <option timestep="0.01"/>
  <statistic extent="2" center="0 0 .7"/>
  <default>
    <default class="cheetah">
      <joint type="hinge" axis="0 1 0" limited="true" damping=".01" armature=".1" stiffness="8"/>
      <geom type="capsule" contype="1" conaffinity="1" condim="3" friction=".4 .1 .1" material="self"/>
    </default>
    <default class="free">
      <joint limited="false" damping="0" armature="0" stiffness="0"/>
    </default>
    <motor ctrlrange="-1 1" ctrllimited="true"/>
  </default>
  <worldbody>
    <geom name="ground" type="plane" conaffinity="1" pos="98 0 0" size="100 .8 .5" material="grid"/>
    <body name="torso" pos="0 0 .7" childclass="cheetah">
      <light name="light" pos="0 0 2" mode="trackcom"/>
      <camera name="side" pos="0 -3 0" quat="0.707 0.707 0 0" mode="trackcom"/>
      <camera name="back" pos="-1.8 -1.3 0.8" xyaxes="0.45 -0.9 0 0.3 0.15 0.94" mode="trackcom"/>
      <joint name="rootx" class="free" type="slide" axis="1 0 0"/>
      <joint name="rootz" class="free" type="slide" axis="0 0 1"/>
      <joint name="rooty" class="free" type="hinge" axis="0 1 0"/>
      <geom name="torso" fromto="-.5 0 0 .5 0 0" size="0.046"/>
      <geom name="head" pos=".6 0 .1" euler="0 50 0" size="0.046 .15"/>
      <body name="bthigh" pos="-.5 0 0">
        <joint name="bthigh" range="-30 60" stiffness="240" damping="6"/>
        <geom name="bthigh" pos=".1 0 -.13" euler="0 -218 0" size="0.046 .145"/>
        <body name="bshin" pos=".16 0 -.25">
          <joint name="bshin" range="-50 50" stiffness="180" damping="4.5"/>
          <geom name="bshin" pos="-.14 0 -.07" euler="0 -116 0" size="0.046 .15"/>
          <body name="bfoot" pos="-.28 0 -.14">
            <joint name="bfoot" range="-230 50" stiffness="120" damping="3"/>
            <geom name="bfoot" pos=".03 0 -.097" euler="0 -15 0" size="0.046 .094"/>
          </body>
        </body>
      </body>
      <body name="fthigh" pos=".5 0 0">
        <joint name="fthigh" range="-57 .40" stiffness="180" damping="4.5"/>
        <geom name="fthigh" pos="-.07 0 -.12" euler="0 30 0" size="0.046 .133"/>
        <body name="fshin" pos="-.14 0 -.24">
          <joint name="fshin" range="-70 50" stiffness="120" damping="3"/>
          <geom name="fshin" pos=".065 0 -.09" euler="0 -34 0" size="0.046 .106"/>
          <body name="ffoot" pos=".13 0 -.18">
            <joint name="ffoot" range="-28 28" stiffness="60" damping="1.5"/>
            <geom name="ffoot" pos=".045 0 -.07" euler="0 -34 0" size="0.046 .07"/>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
  <sensor>
    <subtreelinvel name="torso_subtreelinvel" body="torso"/>
  </sensor>
  <actuator>
    <motor name="bthigh" joint="bthigh" gear="120"/>
    <motor name="bshin" joint="bshin" gear="90"/>
    <motor name="bfoot" joint="bfoot" gear="60"/>
    <motor name="fthigh" joint="fthigh" gear="90"/>
    <motor name="fshin" joint="fshin" gear="60"/>
    <motor name="ffoot" joint="ffoot" gear="30"/>
  </actuator>
</mujoco>
)";
}

constexpr double kRunSpeed = 10.0;
constexpr int kSettleSteps = 200;

class CheetahRun : public Task {
 public:
  std::string name() const override { return "cheetah_run"; }
  std::string domain() const override { return "cheetah"; }
  TaskTraits traits() const override { return dmc_traits(DcsTraits{1.0, true}, /*white_floor_domain=*/true); }
  std::string mjcf(const VisualStyle& style) const override { return cheetah_mjcf(style); }
  double control_timestep() const override { return 0.01; }

  void bind(const mjModel* m) override {
    velocity_sensor_ = mj_name2id(m, mjOBJ_SENSOR, "torso_subtreelinvel");
    if (velocity_sensor_ < 0) throw std::runtime_error("cheetah model lacks torso_subtreelinvel");
  }

  // Limited hinges uniform in range (root joints stay 0), then 200 passive physics steps.
  // No forward between writing qpos and the first step: as in dm_control, the first mj_step2
  // runs on the kinematics of the reset pose (see docs/tasks.md §2.2 and 7.11).
  void initialize_episode(Physics& p, Rng& rng) override {
    for (int j = 0; j < p.m->njnt; ++j) {
      if (!p.m->jnt_limited[j]) continue;
      p.d->qpos[p.m->jnt_qposadr[j]] = rng.uniform(p.m->jnt_range[2 * j], p.m->jnt_range[2 * j + 1]);
    }
    for (int i = 0; i < kSettleSteps; ++i) p.control_step(1);  // ctrl is 0 after mj_resetData
    p.d->time = 0.0;
  }

  // clip(vx / 10, 0, 1) written as dm_control's tolerance.
  double reward(const Physics& p) const override {
    const double vx = sensor_data(p, velocity_sensor_)[0];
    return tolerance(vx, kRunSpeed, kInf, kRunSpeed, Sigmoid::Linear, 0.0);
  }

  // position = qpos[1:] (rootx dropped), velocity = qvel: 8 + 9 = 17.
  void observe(const Physics& p, std::vector<double>& out) const override {
    out.clear();
    append(out, p.d->qpos + 1, p.m->nq - 1);
    append(out, p.d->qvel, p.m->nv);
  }

 private:
  int velocity_sensor_ = -1;
};

static TaskRegistration reg_run("cheetah_run", [] { return std::unique_ptr<Task>(new CheetahRun()); });

}  // namespace

void link_task_cheetah() {}

}  // namespace hrssm::env
