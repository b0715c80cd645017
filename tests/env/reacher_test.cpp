// Reacher easy against docs/tasks.md §2.4.
#include <gtest/gtest.h>

#include <cmath>

#include "env/domain_test_support.h"

using namespace hrssm;
using namespace hrssm::env;
using namespace hrssm::env::domain_test;

namespace {

constexpr double kDeg = M_PI / 180.0;

// Planar forward kinematics of the two links (arm 0.12 to the wrist, 0.12 on to the finger).
std::array<double, 2> finger_xy(double shoulder, double wrist) {
  return {0.12 * std::cos(shoulder) + 0.12 * std::cos(shoulder + wrist),
          0.12 * std::sin(shoulder) + 0.12 * std::sin(shoulder + wrist)};
}

void place_target(Physics& p, double x, double y) {
  const int t = mj_name2id(p.m, mjOBJ_GEOM, "target");
  p.m->geom_pos[3 * t + 0] = x;
  p.m->geom_pos[3 * t + 1] = y;
  mj_forward(p.m, p.d);
}

}  // namespace

TEST(Reacher, ModelStructureMassesAndCamera) {
  auto e = make_physics_env("reacher_easy");
  const mjModel* m = e->physics().m;
  EXPECT_EQ(body_names(m), (std::vector<std::string>{"world", "arm", "hand", "finger"}));
  EXPECT_EQ(joint_names(m), (std::vector<std::string>{"shoulder", "wrist"}));
  EXPECT_FALSE(m->jnt_limited[0]);
  EXPECT_TRUE(m->jnt_limited[1]);
  EXPECT_NEAR(m->jnt_range[2], -160 * kDeg, 1e-12);
  EXPECT_NEAR(m->jnt_range[3], 160 * kDeg, 1e-12);
  for (int j = 0; j < 2; ++j) {
    EXPECT_DOUBLE_EQ(m->dof_damping[j], 0.01);
    EXPECT_DOUBLE_EQ(m->jnt_axis[3 * j + 2], 1.0);
    EXPECT_DOUBLE_EQ(m->actuator_gear[6 * j], 0.05);
    EXPECT_TRUE(m->actuator_ctrllimited[j]);
  }
  EXPECT_DOUBLE_EQ(m->opt.timestep, 0.02);
  EXPECT_TRUE(m->opt.disableflags & mjDSBL_CONTACT);
  EXPECT_EQ(e->n_sub_steps(), 1);
  EXPECT_DOUBLE_EQ(m->stat.extent, 0.66);
  EXPECT_DOUBLE_EQ(m->stat.center[2], 0.01);
  EXPECT_EQ(e->obs_dim(), 6);
  EXPECT_EQ(e->action_dim(), 2);
  // Masses (2.2.2): capsules r 0.01 of length 0.12 / 0.1 and the r 0.01 sphere, density 1000.
  expect_rel(m->body_mass[1], 0.041888, 1e-4, "arm");
  expect_rel(m->body_mass[2], 0.035605, 1e-4, "hand");
  expect_rel(m->body_mass[3], 0.0041888, 1e-4, "finger");
  EXPECT_NEAR(m->body_mass[1], 1000 * M_PI * (1e-4 * 0.12 + 4.0 / 3 * 1e-6), 1e-12);
  // The four walls are planes whose normals point inward.
  for (const char* w : {"wall_x", "wall_y", "wall_neg_x", "wall_neg_y"}) {
    const int g = mj_name2id(m, mjOBJ_GEOM, w);
    ASSERT_GE(g, 0) << w;
    EXPECT_EQ(m->geom_type[g], mjGEOM_PLANE);
    const double* pos = e->physics().d->geom_xpos + 3 * g;
    const double* mat = e->physics().d->geom_xmat + 9 * g;
    const double normal_dot_centre = pos[0] * mat[2] + pos[1] * mat[5];  // normal = local z column
    EXPECT_NEAR(normal_dot_centre, -0.3, 1e-9) << w;
    EXPECT_NEAR(pos[2], 0.02, 1e-12) << w;
  }
  // Camera 0 "fixed": straight down from (0, 0, 0.75), identity orientation.
  EXPECT_STREQ(mj_id2name(m, mjOBJ_CAMERA, 0), "fixed");
  expect_camera_pose(e->physics(), 0, {0, 0, 0.75}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1});
  EXPECT_EQ(m->cam_mode[1], mjCAMLIGHT_TRACK);
}

TEST(Reacher, RewardIsOneWithinTheSummedRadii) {
  auto e = make_physics_env("reacher_easy");
  e->reset();
  auto& p = e->physics();
  const double sh = 0.3, wr = -0.5;
  set_state(p, {sh, wr}, {0.0, 0.0});
  const auto f = finger_xy(sh, wr);
  const double* fp = p.d->geom_xpos + 3 * mj_name2id(p.m, mjOBJ_GEOM, "finger");
  EXPECT_NEAR(fp[0], f[0], 1e-12);
  EXPECT_NEAR(fp[1], f[1], 1e-12);
  // Easy target radius 0.05 + finger radius 0.01 = 0.06.
  place_target(p, f[0] + 0.059, f[1]);
  EXPECT_EQ(e->task().reward(p), 1.0);
  place_target(p, f[0] + 0.03, f[1] - 0.05);  // distance 0.0583
  EXPECT_EQ(e->task().reward(p), 1.0);
  place_target(p, f[0], f[1] + 0.061);
  EXPECT_EQ(e->task().reward(p), 0.0);
  place_target(p, -f[0], -f[1]);
  EXPECT_EQ(e->task().reward(p), 0.0);

  std::vector<double> obs;
  set_state(p, {sh, wr}, {0.7, -0.2});
  place_target(p, 0.1, -0.05);
  e->task().observe(p, obs);
  ASSERT_EQ(obs.size(), 6u);
  EXPECT_NEAR(obs[0], sh, 1e-12);
  EXPECT_NEAR(obs[1], wr, 1e-12);
  EXPECT_NEAR(obs[2], 0.1 - f[0], 1e-12);
  EXPECT_NEAR(obs[3], -0.05 - f[1], 1e-12);
  EXPECT_NEAR(obs[4], 0.7, 1e-12);
  EXPECT_NEAR(obs[5], -0.2, 1e-12);
}

TEST(Reacher, ResetDistributionAndTargetInfo) {
  auto e = make_physics_env("reacher_easy", 41);
  std::vector<std::vector<double>> q;
  int quadrant_hits[4] = {0, 0, 0, 0};
  double rmin = 1, rmax = 0;
  const int target = mj_name2id(e->physics().m, mjOBJ_GEOM, "target");
  for (int i = 0; i < 50; ++i) {
    e->reset();
    const auto& p = e->physics();
    q.emplace_back(p.d->qpos, p.d->qpos + 2);
    EXPECT_EQ(p.m->geom_size[3 * target], 0.05);
    const double x = p.m->geom_pos[3 * target], y = p.m->geom_pos[3 * target + 1];
    EXPECT_EQ(p.m->geom_pos[3 * target + 2], 0.01);
    const double r = std::hypot(x, y);
    EXPECT_GE(r, 0.05);
    EXPECT_LE(r, 0.20);
    rmin = std::min(rmin, r);
    rmax = std::max(rmax, r);
    quadrant_hits[(x >= 0 ? 0 : 1) + (y >= 0 ? 0 : 2)]++;
    // The final reset forward placed the geom where the model says.
    EXPECT_EQ(p.d->geom_xpos[3 * target], x);
    EXPECT_EQ(p.d->geom_xpos[3 * target + 1], y);
    // reset_info reports it.
    const auto info = e->reset_info();
    ASSERT_TRUE(info.contains("target_pos"));
    EXPECT_EQ(info["target_pos"][0].get<double>(), x);
    EXPECT_EQ(info["target_pos"][1].get<double>(), y);
    EXPECT_EQ(info["target_pos"][2].get<double>(), 0.01);
    EXPECT_EQ(info["target_size"].get<double>(), 0.05);
  }
  expect_uniform_spread(q, 0, -M_PI, M_PI, "shoulder");
  expect_uniform_spread(q, 1, -160 * kDeg, 160 * kDeg, "wrist");
  EXPECT_LT(rmin, 0.08);
  EXPECT_GT(rmax, 0.17);
  for (int k = 0; k < 4; ++k) EXPECT_GT(quadrant_hits[k], 3) << "quadrant " << k;
}

TEST(Reacher, FullEpisodeAndDeterminism) {
  check_full_episode("reacher_easy", 3);
  EXPECT_EQ(qpos_trajectory("reacher_easy", 7, 100), qpos_trajectory("reacher_easy", 7, 100));
  EXPECT_NE(qpos_trajectory("reacher_easy", 7, 100), qpos_trajectory("reacher_easy", 8, 100));
  // The target position is part of the seeded reset too.
  auto a = make_physics_env("reacher_easy", 9), b = make_physics_env("reacher_easy", 9);
  a->reset();
  b->reset();
  EXPECT_EQ(a->reset_info(), b->reset_info());
}

TEST(Reacher, AutomaticStatisticEqualsTheSpecs) { expect_automatic_statistic_matches("reacher_easy"); }

TEST(Reacher, Camera0LooksStraightDownWithXRightAndYUp) {
  auto e = make_render_env("reacher_easy", 2);
  e->reset();
  auto& p = e->physics();
  set_state(p, {0.0, 0.0}, {0.0, 0.0});  // arm along +x
  place_target(p, -0.1, 0.1);
  e->render_now();
  const auto& seg = e->last().segmentation;
  EXPECT_FALSE(image_is_constant(e->last().image));
  const auto c = count_segments(p, seg, "target");
  EXPECT_GT(c.agent, 30);
  EXPECT_GT(c.named, 40);  // target disc of radius ~5 px
  // Pinhole projection: fovy 45 deg at depth 0.74 (camera z 0.75, arm z 0.01) gives
  // 32 / (0.74 tan 22.5 deg) = 104 px per metre from the image centre.
  const double px = 32.0 / (0.74 * std::tan(22.5 * kDeg));
  const int hand = mj_name2id(p.m, mjOBJ_GEOM, "hand");
  const int target = mj_name2id(p.m, mjOBJ_GEOM, "target");
  const int hand_col = static_cast<int>(32 + 0.17 * px);  // hand capsule centre, world (0.17, 0)
  EXPECT_EQ(seg[31 * 64 + hand_col], hand);
  EXPECT_EQ(seg[32 * 64 + hand_col], hand);
  EXPECT_NE(seg[31 * 64 + (63 - hand_col)], hand);
  const int t = static_cast<int>(32 - 0.1 * px);  // target at world (-0.1, +0.1): left and up
  EXPECT_EQ(seg[t * 64 + t], target);
  EXPECT_NE(seg[(63 - t) * 64 + t], target);
}

// docs/tasks.md §5a/5b: reacher 0.91 (blue), 0.00 (green sky never seen: the camera looks down), 0.91.
TEST(Reacher, KeyedBackgroundFractionsMatchTheSpec) { expect_keyed_fractions("reacher_easy", 0.91, 0.00, 0.91); }

TEST(Reacher, RegisteredNames) {
  auto t = make_task("dmc_reacher_easy");
  EXPECT_EQ(t->name(), "reacher_easy");
  EXPECT_EQ(t->domain(), "reacher");
  EXPECT_DOUBLE_EQ(t->control_timestep(), 0.02);
  EXPECT_FALSE(t->traits().white_floor_domain);
}
