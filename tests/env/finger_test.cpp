// Finger spin against docs/tasks.md §2.5.
#include <gtest/gtest.h>

#include <cmath>

#include "env/domain_test_support.h"

using namespace hrssm;
using namespace hrssm::env;
using namespace hrssm::env::domain_test;

namespace {
constexpr double kDeg = M_PI / 180.0;
}

TEST(Finger, ModelStructureOptionsAndSensors) {
  auto e = make_physics_env("finger_spin");
  const mjModel* m = e->physics().m;
  EXPECT_EQ(body_names(m), (std::vector<std::string>{"world", "proximal", "distal", "spinner"}));
  EXPECT_EQ(joint_names(m), (std::vector<std::string>{"proximal", "distal", "hinge"}));
  EXPECT_DOUBLE_EQ(m->opt.timestep, 0.01);
  EXPECT_EQ(m->opt.cone, mjCONE_ELLIPTIC);
  EXPECT_EQ(m->opt.iterations, 200);
  EXPECT_TRUE(m->opt.disableflags & mjDSBL_GRAVITY);
  EXPECT_EQ(e->n_sub_steps(), 2);
  EXPECT_DOUBLE_EQ(m->stat.extent, 0.665);
  EXPECT_DOUBLE_EQ(m->stat.center[0], 0.0175);
  EXPECT_DOUBLE_EQ(m->stat.center[2], 0.235);
  EXPECT_EQ(e->obs_dim(), 9);
  EXPECT_EQ(e->action_dim(), 2);
  // Finger joints: limited to +-110 deg, damping 2.5; proximal ref -90 deg (qpos0 = -pi/2).
  for (int j = 0; j < 2; ++j) {
    EXPECT_TRUE(m->jnt_limited[j]);
    EXPECT_NEAR(m->jnt_range[2 * j], -110 * kDeg, 1e-12);
    EXPECT_NEAR(m->jnt_range[2 * j + 1], 110 * kDeg, 1e-12);
    EXPECT_DOUBLE_EQ(m->dof_damping[j], 2.5);
    EXPECT_DOUBLE_EQ(m->jnt_axis[3 * j + 1], -1.0);
  }
  EXPECT_NEAR(m->qpos0[0], -M_PI / 2, 1e-12);
  EXPECT_NEAR(m->qpos0[1], 0.0, 1e-12);
  EXPECT_FALSE(m->jnt_limited[2]);
  EXPECT_DOUBLE_EQ(m->dof_damping[2], 0.5);  // the spin task lowers it at reset
  EXPECT_DOUBLE_EQ(m->dof_frictionloss[2], 0.1);
  EXPECT_DOUBLE_EQ(m->actuator_gear[0], 30.0);
  EXPECT_DOUBLE_EQ(m->actuator_gear[6], 15.0);
  // Geom contact defaults: solimp (0, 0.9, 0.01, 0.5, 2); the distal capsule does not collide.
  const int distal = mj_name2id(m, mjOBJ_GEOM, "distal");
  EXPECT_EQ(m->geom_contype[distal], 0);
  EXPECT_EQ(m->geom_conaffinity[distal], 0);
  const int tip = mj_name2id(m, mjOBJ_GEOM, "fingertip");
  EXPECT_DOUBLE_EQ(m->geom_solimp[5 * tip + 0], 0.0);
  EXPECT_DOUBLE_EQ(m->geom_solimp[5 * tip + 1], 0.9);
  EXPECT_DOUBLE_EQ(m->geom_solimp[5 * tip + 2], 0.01);
  EXPECT_DOUBLE_EQ(m->geom_solimp[5 * tip + 3], 0.5);
  // Touch sites are hidden ellipsoids (group 3).
  const int top = mj_name2id(m, mjOBJ_SITE, "touchtop");
  EXPECT_EQ(m->site_type[top], mjGEOM_ELLIPSOID);
  EXPECT_EQ(m->site_group[top], 3);
  // Sensors in the spec's order.
  const mjtSensor types[] = {mjSENS_JOINTPOS, mjSENS_JOINTPOS, mjSENS_JOINTVEL, mjSENS_JOINTVEL,
                             mjSENS_JOINTVEL, mjSENS_FRAMEPOS, mjSENS_FRAMEPOS, mjSENS_FRAMEPOS,
                             mjSENS_TOUCH,    mjSENS_TOUCH,    mjSENS_FRAMEPOS, mjSENS_FRAMEPOS};
  ASSERT_EQ(m->nsensor, 12);
  for (int s = 0; s < 12; ++s) EXPECT_EQ(m->sensor_type[s], types[s]) << "sensor " << s;
  EXPECT_EQ(m->sensor_objtype[7], mjOBJ_XBODY);
  // Light: directional, diffuse 0.6.
  EXPECT_TRUE(m->light_directional[0]);
  EXPECT_FLOAT_EQ(m->light_diffuse[0], 0.6f);
}

TEST(Finger, MassesAndCamera) {
  auto e = make_physics_env("finger_spin");
  const mjModel* m = e->physics().m;
  expect_rel(m->body_mass[1], 0.83345, 2e-5, "proximal");
  expect_rel(m->body_mass[2], 0.68678, 2e-5, "distal");
  expect_rel(m->body_mass[3], 2.45882, 2e-5, "spinner");
  // Camera 0 "cam0": quat (0.850651, 0.525731, 0, 0), 26.6 deg down from (0, -1, 0.8).
  EXPECT_STREQ(mj_id2name(m, mjOBJ_CAMERA, 0), "cam0");
  EXPECT_NEAR(m->cam_quat[0], 0.850651, 1e-6);
  EXPECT_NEAR(m->cam_quat[1], 0.525731, 1e-6);
  const double a = 1 / std::sqrt(5.0), b = 2 / std::sqrt(5.0);
  expect_camera_pose(e->physics(), 0, {0, -1, 0.8}, {1, 0, 0}, {0, a, b}, {0, -b, a});
}

TEST(Finger, SpinRewardThreshold) {
  auto e = make_physics_env("finger_spin");
  e->reset();
  auto& p = e->physics();
  auto reward_at = [&](double hinge_velocity) {
    set_state(p, {0.0, 0.0, 0.0}, {0.0, 0.0, hinge_velocity});
    return e->task().reward(p);
  };
  EXPECT_EQ(reward_at(-16.0), 1.0);
  EXPECT_EQ(reward_at(-15.0), 1.0);  // <= -15 counts
  EXPECT_EQ(reward_at(-14.9), 0.0);
  EXPECT_EQ(reward_at(0.0), 0.0);
  EXPECT_EQ(reward_at(20.0), 0.0);  // spinning the wrong way
}

TEST(Finger, ObservationLayout) {
  auto e = make_physics_env("finger_spin");
  e->reset();
  auto& p = e->physics();
  const double th = 0.7;
  set_state(p, {0.3, -0.4, th}, {1.5, -2.5, 3.5});
  std::vector<double> obs;
  e->task().observe(p, obs);
  ASSERT_EQ(obs.size(), 9u);
  EXPECT_NEAR(obs[0], 0.3, 1e-12);   // proximal angle (absolute qpos)
  EXPECT_NEAR(obs[1], -0.4, 1e-12);  // distal angle
  // The tip site sits 0.13 above the spinner centre; the hinge turns about -y.
  EXPECT_NEAR(obs[2], -0.13 * std::sin(th), 1e-12);
  EXPECT_NEAR(obs[3], 0.13 * std::cos(th), 1e-12);
  EXPECT_NEAR(obs[4], 1.5, 1e-12);
  EXPECT_NEAR(obs[5], -2.5, 1e-12);
  EXPECT_NEAR(obs[6], 3.5, 1e-12);
  // Touch entries are log1p of the touch sensors.
  const int top = p.m->sensor_adr[mj_name2id(p.m, mjOBJ_SENSOR, "touchtop")];
  const int bottom = p.m->sensor_adr[mj_name2id(p.m, mjOBJ_SENSOR, "touchbottom")];
  EXPECT_DOUBLE_EQ(obs[7], std::log1p(p.d->sensordata[top]));
  EXPECT_DOUBLE_EQ(obs[8], std::log1p(p.d->sensordata[bottom]));
}

TEST(Finger, StraightFingerPressesTheSpinnerAndRegistersTouch) {
  // proximal = distal = 0 (90 deg up from the hanging ref) points the finger along +x: the tip
  // reaches x = -0.2 + 0.18 + 0.161 + 0.03 = 0.171, past the spinner cap's surface at 0.14, and
  // the contact lies inside both touch-site ellipsoids.
  auto e = make_physics_env("finger_spin");
  e->reset();
  auto& p = e->physics();
  set_state(p, {0.0, 0.0, 0.0}, {0.0, 0.0, 0.0});
  const double* tip = p.d->geom_xpos + 3 * mj_name2id(p.m, mjOBJ_GEOM, "fingertip");
  EXPECT_NEAR(tip[0], -0.2 + 0.18 + 0.1455, 1e-9);
  EXPECT_NEAR(tip[2], 0.4, 1e-9);
  EXPECT_GT(p.d->ncon, 0);
  std::vector<double> obs;
  e->task().observe(p, obs);
  EXPECT_GT(obs[7], 0.0);
  EXPECT_GT(obs[8], 0.0);
  // Bent away (distal at -110 deg), nothing touches.
  set_state(p, {0.0, -110 * kDeg, 0.0}, {0.0, 0.0, 0.0});
  EXPECT_EQ(p.d->ncon, 0);
  e->task().observe(p, obs);
  EXPECT_EQ(obs[7], 0.0);
  EXPECT_EQ(obs[8], 0.0);
}

TEST(Finger, SpinResetDistribution) {
  auto e = make_physics_env("finger_spin", 51);
  const auto& m = e->physics().m;
  std::vector<std::vector<double>> q;
  for (int i = 0; i < 50; ++i) {
    e->reset();
    q.emplace_back(e->physics().d->qpos, e->physics().d->qpos + 3);
    EXPECT_EQ(e->physics().d->ncon, 0);  // contact-free start
    for (int k = 0; k < 3; ++k) EXPECT_EQ(e->physics().d->qvel[k], 0.0);
  }
  expect_uniform_spread(q, 0, -110 * kDeg, 110 * kDeg, "proximal");
  expect_uniform_spread(q, 1, -110 * kDeg, 110 * kDeg, "distal");
  expect_uniform_spread(q, 2, -M_PI, M_PI, "hinge");
  // The spin task hides target and tip and lowers the spinner damping.
  EXPECT_EQ(m->site_rgba[4 * mj_name2id(m, mjOBJ_SITE, "target") + 3], 0.0f);
  EXPECT_EQ(m->site_rgba[4 * mj_name2id(m, mjOBJ_SITE, "tip") + 3], 0.0f);
  EXPECT_DOUBLE_EQ(m->dof_damping[2], 0.03);
}

TEST(Finger, NoGravityMeansRestStaysAtRest) {
  auto e = make_physics_env("finger_spin", 5);
  e->reset();
  std::vector<double> q0(e->physics().d->qpos, e->physics().d->qpos + 3);
  for (int t = 0; t < 50; ++t) e->step(std::vector<float>{0.0f, 0.0f});
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(e->physics().d->qpos[k], q0[k], 1e-9);
}

TEST(Finger, FullEpisodeAndDeterminism) {
  check_full_episode("finger_spin", 3);
  EXPECT_EQ(qpos_trajectory("finger_spin", 7, 100), qpos_trajectory("finger_spin", 7, 100));
  EXPECT_NE(qpos_trajectory("finger_spin", 7, 100), qpos_trajectory("finger_spin", 8, 100));
}

TEST(Finger, AutomaticStatisticEqualsTheSpecs) { expect_automatic_statistic_matches("finger_spin"); }

TEST(Finger, Camera0SeesFingerAndSpinner) {
  auto e = make_render_env("finger_spin", 2);
  const auto& ts = e->reset();
  EXPECT_FALSE(image_is_constant(ts.image));
  const auto c = count_segments(e->physics(), ts.segmentation);
  EXPECT_GT(c.agent, 150);
  EXPECT_GT(c.world, 300);
  // Finger on the left half, spinner on the right half of the image.
  const mjModel* m = e->physics().m;
  int left_finger = 0, right_spinner = 0;
  for (int r = 0; r < 64; ++r)
    for (int col = 0; col < 64; ++col) {
      const int id = ts.segmentation[r * 64 + col];
      if (id < 0) continue;
      if (col < 32 && (m->geom_bodyid[id] == 1 || m->geom_bodyid[id] == 2)) ++left_finger;
      if (col >= 32 && m->geom_bodyid[id] == 3) ++right_spinner;
    }
  EXPECT_GT(left_finger, 50);
  EXPECT_GT(right_spinner, 50);
}

// docs/tasks.md §5a/5b: finger 0.93 (blue), 0.70 / 0.93 (green).
TEST(Finger, KeyedBackgroundFractionsMatchTheSpec) { expect_keyed_fractions("finger_spin", 0.93, 0.70, 0.93); }

TEST(Finger, RegisteredNames) {
  auto t = make_task("dmc_finger_spin");
  EXPECT_EQ(t->name(), "finger_spin");
  EXPECT_EQ(t->domain(), "finger");
  EXPECT_DOUBLE_EQ(t->control_timestep(), 0.02);
  EXPECT_FALSE(t->traits().white_floor_domain);
}
