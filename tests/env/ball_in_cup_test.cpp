// Ball-in-cup catch against docs/tasks.md §2.6.
#include <gtest/gtest.h>

#include <cmath>

#include "env/domain_test_support.h"

using namespace hrssm;
using namespace hrssm::env;
using namespace hrssm::env::domain_test;

TEST(BallInCup, ModelStructureOptionsAndTendon) {
  auto e = make_physics_env("ball_in_cup_catch");
  const mjModel* m = e->physics().m;
  EXPECT_EQ(body_names(m), (std::vector<std::string>{"world", "cup", "ball"}));
  EXPECT_EQ(joint_names(m), (std::vector<std::string>{"cup_x", "cup_z", "ball_x", "ball_z"}));
  for (int j = 0; j < 4; ++j) {
    EXPECT_EQ(m->jnt_type[j], mjJNT_SLIDE);
    EXPECT_FALSE(m->jnt_limited[j]);
  }
  // Cup slides are sprung (stiffness 20) and damped (3); the ball's are free.
  EXPECT_DOUBLE_EQ(m->jnt_stiffness[0], 20.0);
  EXPECT_DOUBLE_EQ(m->dof_damping[1], 3.0);
  EXPECT_DOUBLE_EQ(m->jnt_stiffness[2], 0.0);
  EXPECT_DOUBLE_EQ(m->dof_damping[3], 0.0);
  EXPECT_DOUBLE_EQ(m->opt.timestep, 0.002);
  EXPECT_EQ(m->opt.integrator, mjINT_EULER);
  EXPECT_EQ(m->opt.disableflags, 0);
  EXPECT_EQ(e->n_sub_steps(), 10);
  EXPECT_DOUBLE_EQ(m->stat.extent, 0.668);
  EXPECT_DOUBLE_EQ(m->stat.center[2], 0.274);
  EXPECT_EQ(e->obs_dim(), 8);
  EXPECT_EQ(e->action_dim(), 2);
  for (int a = 0; a < 2; ++a) EXPECT_DOUBLE_EQ(m->actuator_gear[6 * a], 5.0);
  ASSERT_EQ(m->ntendon, 1);
  EXPECT_TRUE(m->tendon_limited[0]);
  EXPECT_DOUBLE_EQ(m->tendon_range[1], 0.3);
  EXPECT_DOUBLE_EQ(m->tendon_width[0], 0.003);
  // The target site is hidden (group 4), the cup site visible (group 0).
  EXPECT_EQ(m->site_group[mj_name2id(m, mjOBJ_SITE, "target")], 4);
  EXPECT_EQ(m->site_group[mj_name2id(m, mjOBJ_SITE, "cup")], 0);
  const int self = mj_name2id(m, mjOBJ_MATERIAL, "self");
  int cup_geoms = 0;
  for (int g = 0; g < m->ngeom; ++g)
    if (m->geom_bodyid[g] == 1) {
      ++cup_geoms;
      EXPECT_EQ(m->geom_matid[g], self);
      EXPECT_EQ(m->geom_type[g], mjGEOM_CAPSULE);
    }
  EXPECT_EQ(cup_geoms, 5);
}

TEST(BallInCup, MassesAndCamera) {
  auto e = make_physics_env("ball_in_cup_catch");
  const mjModel* m = e->physics().m;
  expect_rel(m->body_mass[1], 0.065153, 2e-5, "cup");
  expect_rel(m->body_mass[2], 0.06545, 1e-4, "ball");
  EXPECT_NEAR(m->body_mass[2], 1000 * 4.0 / 3 * M_PI * std::pow(0.025, 3), 1e-12);
  EXPECT_STREQ(mj_id2name(m, mjOBJ_CAMERA, 0), "cam0");
  const double a = 1 / std::sqrt(5.0), b = 2 / std::sqrt(5.0);
  expect_camera_pose(e->physics(), 0, {0, -1, 0.8}, {1, 0, 0}, {0, a, b}, {0, -b, a});
}

TEST(BallInCup, RewardInsideTheTargetBox) {
  auto e = make_physics_env("ball_in_cup_catch");
  e->reset();
  auto& p = e->physics();
  // Target site centre: cup (0, 0.6) + (0, -0.05) = z 0.55; ball body at z 0.2 + ball_z.
  auto reward_at = [&](double cup_x, double cup_z, double ball_x, double ball_z) {
    set_state(p, {cup_x, cup_z, ball_x, ball_z}, {0, 0, 0, 0});
    return e->task().reward(p);
  };
  EXPECT_EQ(reward_at(0, 0, 0, 0.35), 1.0);
  EXPECT_EQ(reward_at(0, 0, 0.024, 0.35), 1.0);
  EXPECT_EQ(reward_at(0, 0, -0.026, 0.35), 0.0);
  EXPECT_EQ(reward_at(0, 0, 0, 0.35 + 0.0249), 1.0);
  EXPECT_EQ(reward_at(0, 0, 0, 0.35 - 0.0251), 0.0);
  EXPECT_EQ(reward_at(0.1, -0.05, 0.1, 0.30), 1.0);  // follows the cup
  EXPECT_EQ(reward_at(0.1, 0, 0, 0.35), 0.0);
  EXPECT_EQ(reward_at(0, 0, 0, 0.0), 0.0);           // hanging below

  std::vector<double> obs;
  set_state(p, {0.01, -0.02, 0.03, 0.3}, {0.5, 0.6, 0.7, 0.8});
  e->task().observe(p, obs);
  EXPECT_EQ(obs, (std::vector<double>{0.01, -0.02, 0.03, 0.3, 0.5, 0.6, 0.7, 0.8}));
}

TEST(BallInCup, CatchResetDistribution) {
  auto e = make_physics_env("ball_in_cup_catch", 61);
  std::vector<std::vector<double>> q;
  for (int i = 0; i < 50; ++i) {
    e->reset();
    const auto& p = e->physics();
    q.emplace_back(p.d->qpos, p.d->qpos + 4);
    EXPECT_EQ(p.d->ncon, 0);
    EXPECT_EQ(p.d->qpos[0], 0.0);  // the cup stays at rest
    EXPECT_EQ(p.d->qpos[1], 0.0);
    // Ball centre: x in [-0.2, 0.2], world z in [0.4, 0.7].
    const double* ball = p.d->xpos + 3 * 2;
    EXPECT_GE(ball[2], 0.4 - 1e-12);
    EXPECT_LE(ball[2], 0.7 + 1e-12);
  }
  expect_uniform_spread(q, 2, -0.2, 0.2, "ball_x");
  expect_uniform_spread(q, 3, 0.2, 0.5, "ball_z");
}

TEST(BallInCup, StringHoldsTheFallingBall) {
  // With no action, the ball dropped from just below the cup falls until the 0.3 m string is taut
  // and never gets much further away (the tendon limit is soft, so allow 1 cm).
  auto e = make_physics_env("ball_in_cup_catch", 8);
  e->reset();
  auto& p = e->physics();
  set_state(p, {0, 0, 0, 0.1}, {0, 0, 0, 0});  // ball at world z 0.3, cup site at 0.492
  EXPECT_NEAR(p.d->ten_length[0], 0.192, 1e-9);
  double longest = 0.0, lowest = 1.0;
  for (int t = 0; t < 100; ++t) {
    e->step(std::vector<float>{0.0f, 0.0f});
    longest = std::max(longest, p.d->ten_length[0]);
    lowest = std::min(lowest, p.d->xpos[3 * 2 + 2]);
    EXPECT_EQ(e->last().reward, 0.0);
  }
  EXPECT_GT(longest, 0.29);
  EXPECT_LT(longest, 0.31);
  EXPECT_LT(lowest, 0.2);
}

TEST(BallInCup, FullEpisodeAndDeterminism) {
  check_full_episode("ball_in_cup_catch", 3);
  EXPECT_EQ(qpos_trajectory("ball_in_cup_catch", 7, 100), qpos_trajectory("ball_in_cup_catch", 7, 100));
  EXPECT_NE(qpos_trajectory("ball_in_cup_catch", 7, 100), qpos_trajectory("ball_in_cup_catch", 8, 100));
}

TEST(BallInCup, AutomaticStatisticEqualsTheSpecs) { expect_automatic_statistic_matches("ball_in_cup_catch"); }

TEST(BallInCup, Camera0SeesCupAndBall) {
  auto e = make_render_env("ball_in_cup_catch", 2);
  const auto& ts = e->reset();
  EXPECT_FALSE(image_is_constant(ts.image));
  const mjModel* m = e->physics().m;
  int cup = 0, ball = 0;
  for (int id : ts.segmentation) {
    if (id < 0) continue;
    if (m->geom_bodyid[id] == 1) ++cup;
    if (m->geom_bodyid[id] == 2) ++ball;
  }
  EXPECT_GT(cup, 20);
  EXPECT_GT(ball, 5);  // r 0.025 at ~1.1 m: a disc of radius ~1.8 px
  EXPECT_GT(count_segments(e->physics(), ts.segmentation).world, 300);
}

// docs/tasks.md §5a/5b: ball_in_cup 0.99 (blue, the string is keyed too), 0.75 / 0.99 (green).
TEST(BallInCup, KeyedBackgroundFractionsMatchTheSpec) {
  expect_keyed_fractions("ball_in_cup_catch", 0.99, 0.75, 0.99);
}

TEST(BallInCup, RegisteredNames) {
  for (const char* alias : {"ball_in_cup_catch", "cup_catch", "dmc_cup_catch", "dmc_ball_in_cup_catch"}) {
    auto t = make_task(alias);
    EXPECT_EQ(t->name(), "ball_in_cup_catch") << alias;
    EXPECT_EQ(t->domain(), "ball_in_cup");
    EXPECT_DOUBLE_EQ(t->control_timestep(), 0.02);
    EXPECT_FALSE(t->traits().white_floor_domain);
  }
}
