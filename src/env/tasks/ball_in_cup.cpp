// Ball-in-cup domain: ball_in_cup_catch (also reachable as "cup_catch" / "dmc_cup_catch").
//
// Implements docs/tasks.md:
//   1.1-1.5  shared visual/asset block (common_assets_xml), explicit limited/ctrllimited;
//   2 table  timestep 0.002 (MuJoCo default, so no <option>), Euler, control timestep 0.02
//            (10 substeps), 1000 control steps;
//   2.6      model (ground, cup body of class "cup" on two sprung, damped slides with five
//            capsules, visible site "cup" and hidden box site "target", free-sliding ball with
//            visible site "ball", the 0.3 m spatial tendon "string"), motors x/z gear 5,
//            the directional light, cameras "cam0" (id 0) and "cam1" (as finger's);
//            catch init (ball_x ~ U(-0.2, 0.2), ball_z ~ U(0.2, 0.5) redrawn until no contact),
//            sparse reward |target - ball| < 0.05 - 0.025 in x and z, observations
//            [qpos(4), qvel(4)].
// Deviations: <statistic extent="0.668" center="0 0 0.274"> written explicitly (the spec's 2.2.2
// automatic values). Capsule masses are 2.2.2's exact ones. The cup geoms are named
// cup_part_0..4 (the spec does not name them). dm_control retries the ball draw without a bound;
// we give up with std::runtime_error after 1000 attempts (never reached in practice: contacts
// only happen for a small part of the draw box).
#include <cmath>
#include <memory>
#include <stdexcept>
#include <string>

#include "env/task.h"
#include "env/task_util.h"

namespace hrssm::env {
namespace {

std::string ball_in_cup_mjcf(const VisualStyle& style) {
  return std::string(R"(<mujoco model="ball in cup">
  <statistic extent="0.668" center="0 0 0.274"/>
)") + common_assets_xml(style) +
         R"(
  <default>
    <motor ctrllimited="true" ctrlrange="-1 1" gear="5"/>
    <default class="cup">
      <joint type="slide" damping="3" stiffness="20"/>
      <geom type="capsule" size="0.008" material="self"/>
    </default>
  </default>
  <worldbody>
    <light name="light" directional="true" pos="0 0 2" dir="0 0 -1" diffuse="0.6 0.6 0.6"
           specular="0.3 0.3 0.3"/>
    <geom name="ground" type="plane" pos="0 0 0" size="0.6 0.2 10" material="grid"/>
    <camera name="cam0" pos="0 -1 0.8" xyaxes="1 0 0 0 1 2"/>
    <camera name="cam1" pos="0 -1 0.4" xyaxes="1 0 0 0 0 1"/>
    <body name="cup" pos="0 0 0.6" childclass="cup">
      <joint name="cup_x" axis="1 0 0"/>
      <joint name="cup_z" axis="0 0 1"/>
      <geom name="cup_part_0" fromto="-0.05 0 0 -0.05 0 -0.075"/>
      <geom name="cup_part_1" fromto="-0.05 0 -0.075 -0.025 0 -0.1"/>
      <geom name="cup_part_2" fromto="-0.025 0 -0.1 0.025 0 -0.1"/>
      <geom name="cup_part_3" fromto="0.025 0 -0.1 0.05 0 -0.075"/>
      <geom name="cup_part_4" fromto="0.05 0 -0.075 0.05 0 0"/>
      <site name="cup" type="sphere" pos="0 0 -0.108" size="0.005" group="0"/>
      <site name="target" type="box" pos="0 0 -0.05" size="0.05 0.006 0.05" group="4"/>
    </body>
    <body name="ball" pos="0 0 0.2">
      <joint name="ball_x" type="slide" axis="1 0 0"/>
      <joint name="ball_z" type="slide" axis="0 0 1"/>
      <geom name="ball" type="sphere" size="0.025" material="effector"/>
      <site name="ball" type="sphere" size="0.005"/>
    </body>
  </worldbody>
  <actuator>
    <motor name="x" joint="cup_x"/>
    <motor name="z" joint="cup_z"/>
  </actuator>
  <tendon>
    <spatial name="string" limited="true" range="0 0.3" width="0.003">
      <site site="ball"/>
      <site site="cup"/>
    </spatial>
  </tendon>
</mujoco>
)";
}

constexpr int kMaxResetAttempts = 1000;

class BallInCupCatch : public Task {
 public:
  std::string name() const override { return "ball_in_cup_catch"; }
  std::string domain() const override { return "ball_in_cup"; }
  TaskTraits traits() const override { return dmc_traits(DcsTraits{0.3, true}); }
  std::string mjcf(const VisualStyle& style) const override { return ball_in_cup_mjcf(style); }
  double control_timestep() const override { return 0.02; }

  void bind(const mjModel* m) override {
    ball_x_qpos_ = m->jnt_qposadr[element_id(m, mjOBJ_JOINT, "ball_x")];
    ball_z_qpos_ = m->jnt_qposadr[element_id(m, mjOBJ_JOINT, "ball_z")];
    target_site_ = element_id(m, mjOBJ_SITE, "target");
    ball_body_ = element_id(m, mjOBJ_BODY, "ball");
    ball_geom_ = element_id(m, mjOBJ_GEOM, "ball");
  }

  // Drop the ball somewhere it does not touch the cup; the cup stays at rest.
  void initialize_episode(Physics& p, Rng& rng) override {
    for (int attempt = 0; attempt < kMaxResetAttempts; ++attempt) {
      p.d->qpos[ball_x_qpos_] = rng.uniform(-0.2, 0.2);
      p.d->qpos[ball_z_qpos_] = rng.uniform(0.2, 0.5);
      p.forward_without_actuation();
      if (p.d->ncon == 0) return;
    }
    throw std::runtime_error("ball_in_cup_catch: no contact-free initial state in 1000 attempts");
  }

  // 1 when the ball centre lies strictly inside the target box shrunk by the ball radius (x, z).
  double reward(const Physics& p) const override {
    const double* target = p.d->site_xpos + 3 * target_site_;
    const double* ball = p.d->xpos + 3 * ball_body_;
    const double* half = p.m->site_size + 3 * target_site_;
    const double radius = p.m->geom_size[3 * ball_geom_];
    const bool in_x = std::abs(target[0] - ball[0]) < half[0] - radius;
    const bool in_z = std::abs(target[2] - ball[2]) < half[2] - radius;
    return in_x && in_z ? 1.0 : 0.0;
  }

  void observe(const Physics& p, std::vector<double>& out) const override {
    out.clear();
    append(out, p.d->qpos, p.m->nq);  // position
    append(out, p.d->qvel, p.m->nv);  // velocity
  }

 private:
  int ball_x_qpos_ = 2, ball_z_qpos_ = 3, target_site_ = 0, ball_body_ = 2, ball_geom_ = 0;
};

}  // namespace

static TaskRegistration reg_ball_in_cup_catch("ball_in_cup_catch",
                                              [] { return std::unique_ptr<Task>(new BallInCupCatch()); });

void link_task_ball_in_cup() {}

}  // namespace hrssm::env
