// Cartpole balance/swingup against docs/tasks.md §2.3.
#include <gtest/gtest.h>

#include <cmath>

#include "env/domain_test_support.h"

using namespace hrssm;
using namespace hrssm::env;
using namespace hrssm::env::domain_test;

TEST(Cartpole, ModelStructureAndOptions) {
  auto e = make_physics_env("cartpole_swingup");
  const mjModel* m = e->physics().m;
  EXPECT_EQ(body_names(m), (std::vector<std::string>{"world", "cart", "pole_1"}));
  EXPECT_EQ(joint_names(m), (std::vector<std::string>{"slider", "hinge_1"}));  // qpos order
  EXPECT_EQ(m->nq, 2);
  EXPECT_EQ(m->nu, 1);
  EXPECT_EQ(m->jnt_type[0], mjJNT_SLIDE);
  EXPECT_TRUE(m->jnt_limited[0]);
  EXPECT_DOUBLE_EQ(m->jnt_range[0], -1.8);
  EXPECT_DOUBLE_EQ(m->jnt_range[1], 1.8);
  EXPECT_DOUBLE_EQ(m->jnt_solref[0], 0.08);
  EXPECT_DOUBLE_EQ(m->dof_damping[0], 5e-4);
  EXPECT_FALSE(m->jnt_limited[1]);
  EXPECT_DOUBLE_EQ(m->dof_damping[1], 2e-6);
  EXPECT_DOUBLE_EQ(m->actuator_gear[0], 10.0);
  EXPECT_TRUE(m->actuator_ctrllimited[0]);
  EXPECT_DOUBLE_EQ(m->opt.timestep, 0.01);
  EXPECT_EQ(m->opt.integrator, mjINT_RK4);
  EXPECT_TRUE(m->opt.disableflags & mjDSBL_CONTACT);
  EXPECT_TRUE(m->opt.enableflags & mjENBL_ENERGY);
  EXPECT_EQ(e->n_sub_steps(), 1);
  EXPECT_DOUBLE_EQ(m->stat.extent, 4.18);
  EXPECT_DOUBLE_EQ(m->stat.center[2], 1.0);
  EXPECT_EQ(m->nmat, 13);
  EXPECT_EQ(mj_name2id(m, mjOBJ_MATERIAL, "grid"), 0);
  EXPECT_EQ(m->geom_matid[mj_name2id(m, mjOBJ_GEOM, "cart")], mj_name2id(m, mjOBJ_MATERIAL, "self"));
  EXPECT_EQ(m->geom_matid[mj_name2id(m, mjOBJ_GEOM, "pole_1")], mj_name2id(m, mjOBJ_MATERIAL, "self"));
  EXPECT_EQ(e->obs_dim(), 5);
  EXPECT_EQ(e->action_dim(), 1);
}

TEST(Cartpole, MassesInertiasAndCamera) {
  auto e = make_physics_env("cartpole_balance");
  const mjModel* m = e->physics().m;
  const int cart = mj_name2id(m, mjOBJ_BODY, "cart"), pole = mj_name2id(m, mjOBJ_BODY, "pole_1");
  EXPECT_DOUBLE_EQ(m->body_mass[cart], 1.0);
  EXPECT_DOUBLE_EQ(m->body_mass[pole], 0.1);
  // Box inertia m/12 (b^2 + c^2) of the 0.4 x 0.3 x 0.2 cart, exactly.
  EXPECT_NEAR(m->body_inertia[3 * cart + 0], 0.13 / 12, 1e-12);
  EXPECT_NEAR(m->body_inertia[3 * cart + 1], 0.20 / 12, 1e-12);
  EXPECT_NEAR(m->body_inertia[3 * cart + 2], 0.25 / 12, 1e-12);
  expect_rel(m->body_inertia[3 * pole + 0], 0.0094246, 1e-4, "pole Ixx");
  expect_rel(m->body_inertia[3 * pole + 1], 0.0094246, 1e-4, "pole Iyy");
  expect_rel(m->body_inertia[3 * pole + 2], 0.00010010, 1e-3, "pole Izz");
  EXPECT_NEAR(m->body_ipos[3 * pole + 2], 0.5, 1e-12);
  // Camera 0 "fixed": at (0, -4, 1) looking along +y.
  EXPECT_STREQ(mj_id2name(m, mjOBJ_CAMERA, 0), "fixed");
  EXPECT_EQ(m->cam_mode[0], mjCAMLIGHT_FIXED);
  expect_camera_pose(e->physics(), 0, {0, -4, 1}, {1, 0, 0}, {0, 0, 1}, {0, -1, 0});
  EXPECT_EQ(m->cam_mode[1], mjCAMLIGHT_TARGETBODY);
  EXPECT_EQ(m->cam_targetbodyid[1], cart);
}

TEST(Cartpole, RewardAndObservationOnHandSetStates) {
  auto e = make_physics_env("cartpole_balance");
  auto& p = e->physics();
  // Upright, centred, still, no control: every factor is 1.
  set_state(p, {0.0, 0.0}, {0.0, 0.0}, {0.0});
  EXPECT_NEAR(e->task().reward(p), 1.0, 1e-12);
  // Hanging straight down: upright = 0.
  set_state(p, {0.0, M_PI}, {0.0, 0.0}, {0.0});
  EXPECT_NEAR(e->task().reward(p), 0.0, 1e-12);
  // A general state, factor by factor (docs/tasks.md §2.3 and 3).
  const double x = 0.5, th = 0.3, w = 1.0, u = 0.4;
  set_state(p, {x, th}, {0.2, w}, {u});
  const double upright = (std::cos(th) + 1) / 2;
  const double centered = (1 + gaussian01(x / 2)) / 2;
  const double small_control = (4 + (1 - u * u)) / 5;
  const double small_velocity = (1 + gaussian01(w / 5)) / 2;
  EXPECT_NEAR(e->task().reward(p), upright * centered * small_control * small_velocity, 1e-12);
  // Full control gives small_control 4/5.
  set_state(p, {0.0, 0.0}, {0.0, 0.0}, {1.0});
  EXPECT_NEAR(e->task().reward(p), 0.8, 1e-12);

  std::vector<double> obs;
  set_state(p, {x, th}, {0.2, w});
  e->task().observe(p, obs);
  ASSERT_EQ(obs.size(), 5u);
  EXPECT_NEAR(obs[0], x, 1e-12);
  EXPECT_NEAR(obs[1], std::cos(th), 1e-12);  // pole zz
  EXPECT_NEAR(obs[2], std::sin(th), 1e-12);  // pole xz (rotation about +y)
  EXPECT_NEAR(obs[3], 0.2, 1e-12);
  EXPECT_NEAR(obs[4], w, 1e-12);
}

TEST(Cartpole, BalanceResetDistribution) {
  auto e = make_physics_env("cartpole_balance", 21);
  const auto q = reset_qpos_samples(*e, 50);
  expect_uniform_spread(q, 0, -0.1, 0.1, "slider");
  expect_uniform_spread(q, 1, -0.034, 0.034, "hinge_1");
  EXPECT_EQ(e->physics().d->time, 0.0);
}

TEST(Cartpole, SwingupResetDistribution) {
  auto e = make_physics_env("cartpole_swingup", 22);
  std::vector<double> slider, hinge, vel;
  for (int i = 0; i < 50; ++i) {
    e->reset();
    slider.push_back(e->physics().d->qpos[0]);
    hinge.push_back(e->physics().d->qpos[1] - M_PI);
    vel.push_back(e->physics().d->qvel[0]);
    vel.push_back(e->physics().d->qvel[1]);
  }
  // 0.01 * N(0, 1): the sample std of 50 draws is within [0.006, 0.014] with overwhelming odds.
  for (const auto* v : {&slider, &hinge, &vel}) {
    EXPECT_GT(sample_std(*v), 0.006);
    EXPECT_LT(sample_std(*v), 0.014);
    for (double x : *v) EXPECT_LT(std::abs(x), 0.05);
  }
  // The pole starts hanging: upright ~ 0, so the first rewards are tiny.
  EXPECT_LT(e->task().reward(e->physics()), 1e-3);
}

TEST(Cartpole, FullEpisodeAndDeterminism) {
  check_full_episode("cartpole_swingup", 3);
  check_full_episode("cartpole_balance", 4);
  EXPECT_EQ(qpos_trajectory("cartpole_swingup", 7, 100), qpos_trajectory("cartpole_swingup", 7, 100));
  EXPECT_NE(qpos_trajectory("cartpole_swingup", 7, 100), qpos_trajectory("cartpole_swingup", 8, 100));
}

TEST(Cartpole, PositiveActionPushesTheCartRight) {
  // Physics sanity: the cart accelerates with the sign of the action (gear 10 on the slider).
  auto e = make_physics_env("cartpole_balance", 5);
  e->reset();
  const double x0 = e->physics().d->qpos[0];
  for (int t = 0; t < 10; ++t) e->step(std::vector<float>{1.0f});
  EXPECT_GT(e->physics().d->qpos[0], x0 + 0.05);
  EXPECT_GT(e->physics().d->qvel[0], 0.5);
}

TEST(Cartpole, AutomaticStatisticEqualsTheSpecs) { expect_automatic_statistic_matches("cartpole_swingup"); }

TEST(Cartpole, Camera0SeesTheCartInTheMiddle) {
  auto e = make_render_env("cartpole_balance", 2);
  const auto& ts = e->reset();
  ASSERT_EQ(ts.image.size(), 64u * 64u * 3u);
  ASSERT_EQ(ts.segmentation.size(), 64u * 64u);
  EXPECT_FALSE(image_is_constant(ts.image));
  const auto c = count_segments(e->physics(), ts.segmentation);
  EXPECT_GT(c.agent, 40);
  EXPECT_GT(c.world, 200);  // floor (lower rows) and rails
  EXPECT_GT(c.sky, 200);    // above the horizon at height 1 and beyond the floor's far edge
  // The camera looks along +y at the cart's height; its front face hides pole and rails there.
  const int cart = mj_name2id(e->physics().m, mjOBJ_GEOM, "cart");
  for (int r : {31, 32})
    for (int col : {31, 32}) EXPECT_EQ(ts.segmentation[r * 64 + col], cart) << r << "," << col;
  // The top row is sky (row 0 = top of the image).
  EXPECT_EQ(ts.segmentation[32], -1);
}

// docs/tasks.md §5a/5b measured keyed fractions: cartpole 0.97 (blue), 0.66 / 0.98 (green).
TEST(Cartpole, KeyedBackgroundFractionsMatchTheSpec) { expect_keyed_fractions("cartpole_swingup", 0.97, 0.66, 0.98); }

TEST(Cartpole, RegisteredNames) {
  for (const char* n : {"cartpole_balance", "cartpole_swingup"}) {
    auto t = make_task(std::string("dmc_") + n);
    EXPECT_EQ(t->name(), n);
    EXPECT_EQ(t->domain(), "cartpole");
    EXPECT_DOUBLE_EQ(t->control_timestep(), 0.01);
    EXPECT_FALSE(t->traits().white_floor_domain);
  }
}
