// walker_stand / walker_walk / walker_run against docs/tasks.md §2.1 and closed forms.
#include <gtest/gtest.h>

#include <cmath>

#include "env/env.h"
#include "env/tolerance.h"
#include "task_checks.h"

using namespace hrssm;
using namespace hrssm::env;
using namespace hrssm::env::testing;

namespace {

const double kGaussAtHalfMargin = std::pow(0.1, 0.25);  // gaussian v=0.1 at d=1/2 is v^(1/4)

double reward_at(const std::string& task, const std::vector<double>& qpos, const std::vector<double>& qvel = {}) {
  Env& env = shared_env(task);
  set_state(env.physics(), qpos, qvel);
  return env.task().reward(env.physics());
}

}  // namespace

TEST(Walker, ModelStructureAndQposOrder) {
  auto env = make_env("walker_walk");
  const mjModel* m = env->physics().m;
  EXPECT_EQ(m->nbody, 8);
  EXPECT_EQ(m->njnt, 9);
  EXPECT_EQ(m->nq, 9);
  EXPECT_EQ(m->nv, 9);
  EXPECT_EQ(m->nu, 6);
  EXPECT_EQ(m->ngeom, 8);
  EXPECT_EQ(m->nmat, 13);
  EXPECT_EQ(m->ntex, 2);
  EXPECT_EQ(m->nsensordata, 3);
  EXPECT_EQ(joint_names(m), (std::vector<std::string>{"rootz", "rootx", "rooty", "right_hip", "right_knee",
                                                      "right_ankle", "left_hip", "left_knee", "left_ankle"}));
  EXPECT_DOUBLE_EQ(m->opt.timestep, 0.0025);
  EXPECT_EQ(env->n_sub_steps(), 10);
  EXPECT_DOUBLE_EQ(m->stat.extent, 2.0);
  EXPECT_DOUBLE_EQ(m->stat.center[2], 1.0);
  // Hinge limits in radians; root joints unlimited.
  const double deg = M_PI / 180.0;
  const double lo[] = {-20, -150, -45}, hi[] = {100, 0, 45};
  for (int j = 3; j < 9; ++j) {
    EXPECT_TRUE(m->jnt_limited[j]);
    EXPECT_NEAR(m->jnt_range[2 * j], lo[(j - 3) % 3] * deg, 1e-12);
    EXPECT_NEAR(m->jnt_range[2 * j + 1], hi[(j - 3) % 3] * deg, 1e-12);
    EXPECT_DOUBLE_EQ(m->dof_damping[j], 0.1);
    EXPECT_DOUBLE_EQ(m->dof_armature[j], 0.01);
  }
  for (int j = 0; j < 3; ++j) {
    EXPECT_FALSE(m->jnt_limited[j]);
    EXPECT_EQ(m->dof_damping[j], 0.0);
  }
  const double gear[] = {100, 50, 20, 100, 50, 20};
  for (int a = 0; a < 6; ++a) {
    EXPECT_DOUBLE_EQ(m->actuator_gear[6 * a], gear[a]);
    EXPECT_TRUE(m->actuator_ctrllimited[a]);
  }
  // Only the floor collides with the body (conaffinity 0 everywhere else).
  EXPECT_EQ(m->geom_conaffinity[0], 1);
  for (int g = 1; g < m->ngeom; ++g) EXPECT_EQ(m->geom_conaffinity[g], 0);
  EXPECT_EQ(m->geom_matid[0], mj_name2id(m, mjOBJ_MATERIAL, "grid"));
  EXPECT_EQ(m->geom_matid[1], mj_name2id(m, mjOBJ_MATERIAL, "self"));
}

TEST(Walker, MassesAndInertiasAreExactCapsules) {
  auto env = make_env("walker_stand");
  const mjModel* m = env->physics().m;
  // Spec (2.2.2) values.
  const double spec[] = {0, 10.673, 4.0579, 2.7814, 2.0944, 4.0579, 2.7814, 2.0944};
  double total = 0.0;
  for (int b = 1; b < 8; ++b) {
    EXPECT_NEAR(m->body_mass[b], spec[b], 1e-3 * spec[b]) << b;
    total += m->body_mass[b];
  }
  EXPECT_NEAR(total, 28.540, 1e-3);
  // Closed form: (radius, half-length) of each body's single capsule.
  const double shape[][2] = {{0, 0}, {.07, .3}, {.05, .225}, {.04, .25}, {.05, .1}, {.05, .225}, {.04, .25}, {.05, .1}};
  for (int b = 1; b < 8; ++b) {
    EXPECT_NEAR(m->body_mass[b], capsule_mass(shape[b][0], shape[b][1]), 1e-9) << b;
    const auto want = capsule_inertia(shape[b][0], shape[b][1]);
    const auto got = sorted_body_inertia(m, b);
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(got[k], want[k], 1e-9 * want[2]) << b << "," << k;
  }
}

TEST(Walker, SideCameraTracksTheCenterOfMass) {
  auto env = make_env("walker_walk");
  const mjModel* m = env->physics().m;
  const mjData* d = env->physics().d;
  EXPECT_STREQ(mj_id2name(m, mjOBJ_CAMERA, 0), "side");
  EXPECT_EQ(m->cam_mode[0], mjCAMLIGHT_TRACKCOM);
  EXPECT_EQ(m->cam_bodyid[0], mj_name2id(m, mjOBJ_BODY, "torso"));
  const double quat[] = {std::sqrt(3.0) / 2.0, 0.5, 0, 0};  // euler (60, 0, 0)
  for (int k = 0; k < 4; ++k) EXPECT_NEAR(m->cam_quat[k], quat[k], 1e-9);
  const double offset[] = {-0.00881, -2.0, 1.22766};
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(m->cam_poscom0[k], offset[k], 1e-5);
  // At qpos0 (after the env's forward) the camera is at (0, -2, 2), looking along (0, .866, -.5).
  set_state(env->physics(), {});
  const double pos[] = {0, -2, 2};
  const double look[] = {0, std::sqrt(3.0) / 2.0, -0.5};
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(d->cam_xpos[k], pos[k], 1e-9);
    EXPECT_NEAR(-d->cam_xmat[3 * k + 2], look[k], 1e-9);
  }
  EXPECT_STREQ(mj_id2name(m, mjOBJ_CAMERA, 1), "back");
}

TEST(Walker, StandRewardOnHandSetStates) {
  // Upright at rest at the initial height 1.3 >= 1.2: standing 1, upright 1.
  EXPECT_NEAR(reward_at("walker_stand", {}), 1.0, 1e-12);
  // Torso at 0.9 (half a margin below 1.2) and pitched 90 degrees: torso zz = 0, upright = 1/2.
  EXPECT_NEAR(reward_at("walker_stand", {-0.4, 0.0, M_PI / 2}), (3.0 * kGaussAtHalfMargin + 0.5) / 4.0, 1e-9);
  // Upside down at 1.3: standing 1, upright 0.
  EXPECT_NEAR(reward_at("walker_stand", {0.0, 0.0, M_PI}), 0.75, 1e-9);
  // Torso at 0.5: d = 0.7/0.6, gaussian = 0.1^(d^2).
  const double d = 0.7 / 0.6;
  EXPECT_NEAR(reward_at("walker_stand", {-0.8}), (3.0 * std::pow(0.1, d * d) + 1.0) / 4.0, 1e-9);
  // Legs do not change the torso terms.
  EXPECT_NEAR(reward_at("walker_stand", {0, 0, 0, 1.0, -1.0, 0.5, -0.2, -2.0, -0.5}), 1.0, 1e-12);
}

TEST(Walker, WalkAndRunRewardsUseTheCenterOfMassVelocity) {
  // At rest: move = 0 (linear, v 0.5 reaches 0 two margins below the speed), reward = stand/6.
  EXPECT_NEAR(reward_at("walker_walk", {}), 1.0 / 6.0, 1e-12);
  EXPECT_NEAR(reward_at("walker_run", {}), 1.0 / 6.0, 1e-12);
  // A pure x translation at 1 m/s moves the CoM at 1 m/s: walk move = 1.
  EXPECT_NEAR(reward_at("walker_walk", {}, {0, 1.0}), 1.0, 1e-12);
  // Run at 1 m/s: d = 7/4, move = 1 - 7/8 = 1/8.
  EXPECT_NEAR(reward_at("walker_run", {}, {0, 1.0}), (5.0 / 8.0 + 1.0) / 6.0, 1e-12);
  EXPECT_NEAR(reward_at("walker_run", {}, {0, 9.0}), 1.0, 1e-12);
  // Walk at 0.75 m/s from a bad pose: stand part times (5 * 0.75 + 1)/6.
  const double stand = (3.0 * kGaussAtHalfMargin + 0.5) / 4.0;
  EXPECT_NEAR(reward_at("walker_walk", {-0.4, 0.0, M_PI / 2}, {0, 0.75}), stand * (5 * 0.75 + 1) / 6.0, 1e-9);
  // Moving backwards earns no move reward.
  EXPECT_NEAR(reward_at("walker_walk", {}, {0, -3.0}), 1.0 / 6.0, 1e-12);
  // A vertical velocity does not count as walking.
  EXPECT_NEAR(reward_at("walker_walk", {}, {2.0}), 1.0 / 6.0, 1e-12);
}

TEST(Walker, ObservationLayout) {
  auto env = make_env("walker_walk");
  Physics& p = env->physics();
  set_state(p, {0.1, 0.2, 0.3, 0.4, -0.5, 0.6, 0.1, -1.0, -0.3}, {1, 2, 3, 4, 5, 6, 7, 8, 9});
  std::vector<double> obs;
  env->task().observe(p, obs);
  ASSERT_EQ(obs.size(), 24u);
  EXPECT_EQ(env->obs_dim(), 24);
  for (int b = 1; b <= 7; ++b) {
    EXPECT_EQ(obs[2 * (b - 1)], p.d->xmat[9 * b + 0]) << b;
    EXPECT_EQ(obs[2 * (b - 1) + 1], p.d->xmat[9 * b + 2]) << b;
  }
  // Torso pitch 0.3: xx = cos, xz = sin.
  EXPECT_NEAR(obs[0], std::cos(0.3), 1e-12);
  EXPECT_NEAR(obs[1], std::sin(0.3), 1e-12);
  EXPECT_NEAR(obs[14], 1.3 + 0.1, 1e-12);  // height
  for (int i = 0; i < 9; ++i) EXPECT_EQ(obs[15 + i], i + 1.0);
}

TEST(Walker, ResetDrawsJointsWithinTheirRanges) {
  auto env = make_env("walker_walk");
  const mjModel* m = env->physics().m;
  const mjData* d = env->physics().d;
  std::vector<double> lo(9, 1e9), hi(9, -1e9);
  for (uint64_t seed = 0; seed < 50; ++seed) {
    env->reset(1000 + seed);
    EXPECT_EQ(d->qpos[0], 0.0);  // rootz
    EXPECT_EQ(d->qpos[1], 0.0);  // rootx
    EXPECT_NEAR(d->xpos[3 + 2], 1.3, 1e-12);
    for (int i = 0; i < 9; ++i) EXPECT_EQ(d->qvel[i], 0.0);
    EXPECT_GE(d->qpos[2], -M_PI);
    EXPECT_LE(d->qpos[2], M_PI);
    for (int j = 3; j < 9; ++j) {
      EXPECT_GE(d->qpos[j], m->jnt_range[2 * j]);
      EXPECT_LE(d->qpos[j], m->jnt_range[2 * j + 1]);
    }
    for (int j = 2; j < 9; ++j) {
      lo[j] = std::min(lo[j], d->qpos[j]);
      hi[j] = std::max(hi[j], d->qpos[j]);
    }
  }
  // Spread: 50 uniform draws cover most of each range.
  EXPECT_LT(lo[2], -2.0);
  EXPECT_GT(hi[2], 2.0);
  for (int j = 3; j < 9; ++j) {
    const double width = m->jnt_range[2 * j + 1] - m->jnt_range[2 * j];
    EXPECT_GT(hi[j] - lo[j], 0.7 * width) << j;
  }
}

TEST(Walker, EpisodeIs500AgentSteps) { expect_500_step_episode("walker_walk"); }

TEST(Walker, SameSeedSameTrajectory) {
  const auto a = qpos_trajectory("walker_run", 7, 40);
  EXPECT_EQ(a, qpos_trajectory("walker_run", 7, 40));
  EXPECT_NE(a, qpos_trajectory("walker_run", 8, 40));
}

TEST(Walker, RegisteredNames) {
  for (const char* name : {"walker_stand", "walker_walk", "walker_run"}) {
    auto t = make_task(name);
    EXPECT_EQ(t->name(), name);
    EXPECT_EQ(t->domain(), "walker");
    EXPECT_TRUE(t->traits().white_floor_domain);
    EXPECT_DOUBLE_EQ(t->control_timestep(), 0.025);
  }
  EXPECT_EQ(canonical_task_name("dmc_walker_run"), "walker_run");
}

TEST(Walker, Camera0SeesTheAgent) { expect_agent_in_view("walker_walk"); }

// The three floor domains honour the style they are compiled in (natural-video grey floor):
// texture 0 is the skybox, texture 1 the grid, material 0 "grid", and the grid is grey.
TEST(Walker, FloorDomainsCompileInTheNaturalVideoStyle) {
  for (const char* name : {"walker_walk", "cheetah_run", "hopper_hop"}) {
    auto task = make_task(name);
    mjModel* grey = compile_mjcf(task->mjcf(VisualStyle::natural_video(task->traits().white_floor_domain)));
    EXPECT_EQ(grey->tex_type[0], mjTEXTURE_SKYBOX) << name;
    EXPECT_EQ(grey->tex_type[1], mjTEXTURE_2D) << name;
    EXPECT_STREQ(mj_id2name(grey, mjOBJ_MATERIAL, 0), "grid") << name;
    EXPECT_STREQ(mj_id2name(grey, mjOBJ_MATERIAL, 1), "self") << name;
    const int adr = grey->tex_adr[1], n = 3 * grey->tex_width[1] * grey->tex_height[1];
    // Grey floor: every grid texel has R == G == B (the standard floor is blue-ish).
    bool all_grey = true;
    for (int i = 0; i < n; i += 3) all_grey = all_grey && grey->tex_rgb[adr + i] == grey->tex_rgb[adr + i + 2];
    EXPECT_TRUE(all_grey) << name;
    mj_deleteModel(grey);
  }
}
