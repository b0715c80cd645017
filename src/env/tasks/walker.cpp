// Planar walker: walker_stand, walker_walk, walker_run.
//
// Implements docs/tasks.md §2.1 (model, reset, reward, observations) on the common facts 1.1-1.5
// (visual/asset block through common_assets_xml, 2.2.2 defaults, explicit limited/ctrllimited),
// 1.6 (stepping, in Env/Physics) and 1.7 (joint randomiser, env/task_util).
// Deviations: capsule masses and inertias are MuJoCo 2.2.2's exact values (torso 10.673 kg ...),
// not the 2.0 cylinder approximation of HRSSM's vendored dm_control, so trajectories do not
// bit-match the reference; reset draws come from hrssm::Rng, not numpy's MT19937.
#include <cmath>
#include <memory>
#include <string>

#include "env/task.h"
#include "env/task_util.h"
#include "env/tolerance.h"

namespace hrssm::env {
namespace {

// Body geometry follows 2.1's table; the foot is a capsule along x centred on the foot body.
std::string walker_leg(const char* side, const char* y) {
  const std::string s = side;
  return R"(
      <body name=")" + s + R"(_thigh" pos="0 )" + y + R"( -.3">
        <joint name=")" + s + R"(_hip" range="-20 100"/>
        <geom name=")" + s + R"(_thigh" fromto="0 0 0 0 0 -.45" size=".05"/>
        <body name=")" + s + R"(_leg" pos="0 0 -.7">
          <joint name=")" + s + R"(_knee" pos="0 0 .25" range="-150 0"/>
          <geom name=")" + s + R"(_leg" fromto="0 0 -.25 0 0 .25" size=".04"/>
          <body name=")" + s + R"(_foot" pos=".06 0 -.25">
            <joint name=")" + s + R"(_ankle" pos="-.06 0 0" range="-45 45"/>
            <geom name=")" + s + R"(_foot" fromto="-.1 0 0 .1 0 0" size=".05"/>
          </body>
        </body>
      </body>)";
}

std::string walker_mjcf(const VisualStyle& style) {
  return R"(<mujoco model="planar walker">)" + common_assets_xml(style) + R"(
  <option timestep="0.0025"/>
  <statistic extent="2" center="0 0 1"/>
  <default>
    <joint damping=".1" armature=".01" limited="true" solimplimit="0 .99 .01"/>
    <geom contype="1" conaffinity="0" friction=".7 .1 .1"/>
    <motor ctrlrange="-1 1" ctrllimited="true"/>
    <site size="0.01"/>
    <default class="walker">
      <geom type="capsule" material="self"/>
      <joint type="hinge" axis="0 -1 0"/>
    </default>
  </default>
  <worldbody>
    <geom name="floor" type="plane" conaffinity="1" pos="248 0 0" size="250 .8 .2" material="grid"
          friction=".7 .1 .1"/>
    <body name="torso" pos="0 0 1.3" childclass="walker">
      <light name="light" pos="0 0 2" mode="trackcom"/>
      <camera name="side" pos="0 -2 .7" euler="60 0 0" mode="trackcom"/>
      <camera name="back" pos="-2 0 .5" xyaxes="0 -1 0 1 0 3" mode="trackcom"/>
      <joint name="rootz" type="slide" axis="0 0 1" limited="false" damping="0" armature="0"/>
      <joint name="rootx" type="slide" axis="1 0 0" limited="false" damping="0" armature="0"/>
      <joint name="rooty" type="hinge" axis="0 1 0" limited="false" damping="0" armature="0"/>
      <geom name="torso" fromto="0 0 -.3 0 0 .3" size=".07"/>)" +
         walker_leg("right", "-.05") + walker_leg("left", ".05") + R"(
    </body>
  </worldbody>
  <sensor>
    <subtreelinvel name="torso_subtreelinvel" body="torso"/>
  </sensor>
  <actuator>
    <motor name="right_hip" joint="right_hip" gear="100"/>
    <motor name="right_knee" joint="right_knee" gear="50"/>
    <motor name="right_ankle" joint="right_ankle" gear="20"/>
    <motor name="left_hip" joint="left_hip" gear="100"/>
    <motor name="left_knee" joint="left_knee" gear="50"/>
    <motor name="left_ankle" joint="left_ankle" gear="20"/>
  </actuator>
</mujoco>
)";
}

constexpr double kStandHeight = 1.2;

class WalkerTask : public Task {
 public:
  // move_speed 0 = stand (no move term); 1 = walk; 8 = run.
  WalkerTask(std::string name, double move_speed) : name_(std::move(name)), speed_(move_speed) {}

  std::string name() const override { return name_; }
  std::string domain() const override { return "walker"; }
  TaskTraits traits() const override { return dmc_traits(DcsTraits{1.0, true}, /*white_floor_domain=*/true); }
  std::string mjcf(const VisualStyle& style) const override { return walker_mjcf(style); }
  double control_timestep() const override { return 0.025; }

  void bind(const mjModel* m) override {
    torso_ = mj_name2id(m, mjOBJ_BODY, "torso");
    velocity_sensor_ = mj_name2id(m, mjOBJ_SENSOR, "torso_subtreelinvel");
    if (torso_ < 0 || velocity_sensor_ < 0) throw std::runtime_error("walker model lacks torso or its sensor");
  }

  // Any pitch, legs uniform in their ranges, torso at 1.3 m, at rest; no settling.
  void initialize_episode(Physics& p, Rng& rng) override { randomize_limited_joints(p.m, p.d, rng); }

  double reward(const Physics& p) const override {
    const double standing = tolerance(body_z(p, torso_), kStandHeight, kInf, kStandHeight / 2);
    const double upright = (1.0 + body_xmat(p, torso_, 2, 2)) / 2.0;
    const double stand_reward = (3.0 * standing + upright) / 4.0;
    if (speed_ == 0.0) return stand_reward;
    const double vx = sensor_data(p, velocity_sensor_)[0];
    const double move = tolerance(vx, speed_, kInf, speed_ / 2, Sigmoid::Linear, 0.5);
    return stand_reward * (5.0 * move + 1.0) / 6.0;
  }

  // orientations (xx, xz of bodies 1..7), height, velocity: 14 + 1 + 9 = 24.
  void observe(const Physics& p, std::vector<double>& out) const override {
    out.clear();
    for (int b = 1; b < p.m->nbody; ++b) {
      out.push_back(body_xmat(p, b, 0, 0));
      out.push_back(body_xmat(p, b, 0, 2));
    }
    out.push_back(body_z(p, torso_));
    append(out, p.d->qvel, p.m->nv);
  }

 private:
  std::string name_;
  double speed_;
  int torso_ = -1;
  int velocity_sensor_ = -1;
};

static TaskRegistration reg_stand("walker_stand", [] { return std::unique_ptr<Task>(new WalkerTask("walker_stand", 0.0)); });
static TaskRegistration reg_walk("walker_walk", [] { return std::unique_ptr<Task>(new WalkerTask("walker_walk", 1.0)); });
static TaskRegistration reg_run("walker_run", [] { return std::unique_ptr<Task>(new WalkerTask("walker_run", 8.0)); });

}  // namespace

void link_task_walker() {}

}  // namespace hrssm::env
