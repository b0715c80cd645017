// Pendulum swingup against docs/tasks.md §2.7.
#include <gtest/gtest.h>

#include <cmath>

#include "env/domain_test_support.h"

using namespace hrssm;
using namespace hrssm::env;
using namespace hrssm::env::domain_test;

namespace {
constexpr double kDeg = M_PI / 180.0;
}

TEST(Pendulum, ModelStructureMassAndCamera) {
  auto e = make_physics_env("pendulum_swingup");
  const mjModel* m = e->physics().m;
  EXPECT_EQ(body_names(m), (std::vector<std::string>{"world", "pole"}));
  EXPECT_EQ(joint_names(m), (std::vector<std::string>{"hinge"}));
  EXPECT_FALSE(m->jnt_limited[0]);
  EXPECT_DOUBLE_EQ(m->dof_damping[0], 0.1);
  EXPECT_DOUBLE_EQ(m->jnt_axis[1], 1.0);
  EXPECT_DOUBLE_EQ(m->opt.timestep, 0.02);
  EXPECT_EQ(m->opt.integrator, mjINT_EULER);
  EXPECT_TRUE(m->opt.disableflags & mjDSBL_CONTACT);
  EXPECT_TRUE(m->opt.enableflags & mjENBL_ENERGY);
  EXPECT_EQ(e->n_sub_steps(), 1);
  EXPECT_DOUBLE_EQ(m->stat.extent, 1.35);
  EXPECT_DOUBLE_EQ(m->stat.center[2], 0.475);
  EXPECT_DOUBLE_EQ(m->actuator_gear[0], 1.0);
  EXPECT_EQ(e->obs_dim(), 3);
  EXPECT_EQ(e->action_dim(), 1);
  // All mass is the 1 kg sphere of radius 0.05: I = 2/5 m r^2 = 0.001 about its centre.
  EXPECT_NEAR(m->body_mass[1], 1.0, 1e-12);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(m->body_inertia[3 + i], 0.001, 1e-12);
  EXPECT_NEAR(m->body_ipos[3 + 2], 0.5, 1e-12);
  EXPECT_EQ(m->geom_matid[mj_name2id(m, mjOBJ_GEOM, "pole")], mj_name2id(m, mjOBJ_MATERIAL, "self"));
  // Camera 0 "fixed": 45 deg down from (0, -1.5, 2), quat (0.92388, 0.382683, 0, 0).
  EXPECT_STREQ(mj_id2name(m, mjOBJ_CAMERA, 0), "fixed");
  EXPECT_NEAR(m->cam_quat[0], 0.92388, 1e-5);
  EXPECT_NEAR(m->cam_quat[1], 0.382683, 1e-6);
  const double h = std::sqrt(0.5);
  expect_camera_pose(e->physics(), 0, {0, -1.5, 2}, {1, 0, 0}, {0, h, h}, {0, -h, h});
  EXPECT_EQ(m->cam_mode[1], mjCAMLIGHT_TARGETBODYCOM);
}

TEST(Pendulum, SparseRewardWithinEightDegrees) {
  auto e = make_physics_env("pendulum_swingup");
  auto& p = e->physics();
  auto reward_at = [&](double angle) {
    set_state(p, {angle}, {0.0});
    return e->task().reward(p);
  };
  EXPECT_EQ(reward_at(0.0), 1.0);
  EXPECT_EQ(reward_at(7.9 * kDeg), 1.0);
  EXPECT_EQ(reward_at(-7.9 * kDeg), 1.0);
  EXPECT_EQ(reward_at(8.1 * kDeg), 0.0);
  EXPECT_EQ(reward_at(-8.1 * kDeg), 0.0);
  EXPECT_EQ(reward_at(M_PI), 0.0);
}

TEST(Pendulum, ObservationIsOrientationThenVelocity) {
  auto e = make_physics_env("pendulum_swingup");
  auto& p = e->physics();
  set_state(p, {1.1}, {-2.5});
  std::vector<double> obs;
  e->task().observe(p, obs);
  ASSERT_EQ(obs.size(), 3u);
  EXPECT_NEAR(obs[0], std::cos(1.1), 1e-12);
  EXPECT_NEAR(obs[1], std::sin(1.1), 1e-12);
  EXPECT_NEAR(obs[2], -2.5, 1e-12);
  // hinge = 0 is upright: the mass sphere sits 0.5 above the pivot at z = 0.6.
  set_state(p, {0.0}, {0.0});
  EXPECT_NEAR(p.d->geom_xpos[3 * mj_name2id(p.m, mjOBJ_GEOM, "mass") + 2], 1.1, 1e-12);
}

TEST(Pendulum, ResetDrawsTheWholeCircle) {
  auto e = make_physics_env("pendulum_swingup", 31);
  const auto q = reset_qpos_samples(*e, 50);
  expect_uniform_spread(q, 0, -M_PI, M_PI, "hinge");
  EXPECT_EQ(e->physics().d->qvel[0], 0.0);
}

TEST(Pendulum, FullEpisodeAndDeterminism) {
  check_full_episode("pendulum_swingup", 3);
  EXPECT_EQ(qpos_trajectory("pendulum_swingup", 7, 100), qpos_trajectory("pendulum_swingup", 7, 100));
  EXPECT_NE(qpos_trajectory("pendulum_swingup", 7, 100), qpos_trajectory("pendulum_swingup", 8, 100));
}

TEST(Pendulum, HangingPendulumStaysDownWithoutTorque) {
  // Gravity holds the hanging pole at the stable equilibrium; the max torque 1 N m cannot lift
  // 1 kg at 0.5 m (m g l = 4.9 N m) past horizontal in one go either.
  auto e = make_physics_env("pendulum_swingup");
  e->reset();
  set_state(e->physics(), {M_PI}, {0.0});
  for (int t = 0; t < 50; ++t) e->step(std::vector<float>{0.0f});
  EXPECT_NEAR(std::fabs(e->physics().d->qpos[0]), M_PI, 1e-6);
  EXPECT_EQ(e->last().reward, 0.0);
}

TEST(Pendulum, AutomaticStatisticEqualsTheSpecs) { expect_automatic_statistic_matches("pendulum_swingup"); }

TEST(Pendulum, Camera0SeesTheUprightPole) {
  auto e = make_render_env("pendulum_swingup", 2);
  e->reset();
  set_state(e->physics(), {0.0}, {0.0});
  e->render_now();
  const auto& ts = e->last();
  EXPECT_FALSE(image_is_constant(ts.image));
  const auto c = count_segments(e->physics(), ts.segmentation);
  EXPECT_GT(c.agent, 20);
  EXPECT_GT(c.world, 64 * 64 / 2);  // 45 deg down: mostly floor
}

// docs/tasks.md §5a/5b: pendulum 0.995 (blue), 0.17 / 0.99 (green; the camera mostly sees floor).
TEST(Pendulum, KeyedBackgroundFractionsMatchTheSpec) { expect_keyed_fractions("pendulum_swingup", 0.995, 0.17, 0.99); }

TEST(Pendulum, SmallOscillationQuarterPeriod) {
  // About the pivot I = 0.001 + 1 * 0.5^2 = 0.251 and m g l = 4.905, so w0^2 = 19.54; damping
  // 0.1 gives w_d = sqrt(w0^2 - (0.1 / (2 I))^2) = 4.416 rad/s. Released 0.05 rad from hanging,
  // the pole first passes the bottom after a quarter period, 0.3557 s.
  auto e = make_physics_env("pendulum_swingup");
  e->reset();
  auto& p = e->physics();
  set_state(p, {M_PI - 0.05}, {0.0}, {0.0});
  const double dt = p.m->opt.timestep;
  double prev = -0.05, crossing = -1.0;
  for (int k = 1; k <= 40 && crossing < 0; ++k) {
    p.control_step(1);
    const double off = p.d->qpos[0] - M_PI;
    if (off >= 0) crossing = dt * (k - 1 + (-prev) / (off - prev));  // linear interpolation
    prev = off;
  }
  const double w0sq = 9.81 * 0.5 / 0.251, zeta_w = 0.1 / (2 * 0.251);
  EXPECT_NEAR(crossing, M_PI / 2 / std::sqrt(w0sq - zeta_w * zeta_w), 0.01);
}

TEST(Pendulum, RegisteredNames) {
  auto t = make_task("dmc_pendulum_swingup");
  EXPECT_EQ(t->name(), "pendulum_swingup");
  EXPECT_EQ(t->domain(), "pendulum");
  EXPECT_DOUBLE_EQ(t->control_timestep(), 0.02);
  EXPECT_FALSE(t->traits().white_floor_domain);
}
