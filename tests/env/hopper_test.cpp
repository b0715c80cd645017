// hopper_stand / hopper_hop against docs/tasks.md §2.8 and closed forms.
#include <gtest/gtest.h>

#include <cmath>

#include "env/env.h"
#include "task_checks.h"

using namespace hrssm;
using namespace hrssm::env;
using namespace hrssm::env::testing;

namespace {

// Torso body capsules: torso (0,0,-.05)->(0,0,.2) r .0653; nose (.08,0,.13)->(.15,0,.14) r .03.
const double kNoseHalf = std::sqrt(0.07 * 0.07 + 0.01 * 0.01) / 2.0;
const double kTorsoMass = capsule_mass(0.0653, 0.125) + capsule_mass(0.03, kNoseHalf);

// Torso CoM z minus foot CoM z at qpos0: the foot body (and its CoM height) is at 1 - .9 = .1.
double height_at_qpos0() {
  const double torso_com_z = 1.0 + (capsule_mass(0.0653, 0.125) * 0.075 + capsule_mass(0.03, kNoseHalf) * 0.135) / kTorsoMass;
  return torso_com_z - 0.1;
}

double reward_at(const std::string& task, const std::vector<double>& qpos, const std::vector<double>& qvel = {},
                 const std::vector<double>& ctrl = {}) {
  Env& env = shared_env(task);
  set_state(env.physics(), qpos, qvel);
  std::copy(ctrl.begin(), ctrl.end(), env.physics().d->ctrl);
  return env.task().reward(env.physics());
}

}  // namespace

TEST(Hopper, ModelStructureAndQposOrder) {
  auto env = make_env("hopper_hop");
  const mjModel* m = env->physics().m;
  EXPECT_EQ(m->nbody, 6);
  EXPECT_EQ(m->njnt, 7);
  EXPECT_EQ(m->nq, 7);
  EXPECT_EQ(m->nu, 4);
  EXPECT_EQ(m->ngeom, 7);
  EXPECT_EQ(m->nsite, 2);
  EXPECT_EQ(m->nsensor, 3);
  EXPECT_EQ(m->nmat, 13);
  EXPECT_EQ(joint_names(m), (std::vector<std::string>{"rootx", "rootz", "rooty", "waist", "hip", "knee", "ankle"}));
  EXPECT_DOUBLE_EQ(m->opt.timestep, 0.005);
  EXPECT_EQ(env->n_sub_steps(), 4);
  EXPECT_DOUBLE_EQ(m->stat.extent, 2.0);
  EXPECT_DOUBLE_EQ(m->stat.center[2], 0.5);
  const double deg = M_PI / 180.0;
  const double lo[] = {-30, -170, 5, -45}, hi[] = {30, 10, 150, 45}, gear[] = {30, 40, 30, 10};
  for (int k = 0; k < 4; ++k) {
    const int j = 3 + k;
    EXPECT_TRUE(m->jnt_limited[j]);
    EXPECT_NEAR(m->jnt_range[2 * j], lo[k] * deg, 1e-12);
    EXPECT_NEAR(m->jnt_range[2 * j + 1], hi[k] * deg, 1e-12);
    EXPECT_DOUBLE_EQ(m->dof_damping[j], 0.05);
    EXPECT_DOUBLE_EQ(m->dof_armature[j], 0.2);
    EXPECT_DOUBLE_EQ(m->actuator_gear[6 * k], gear[k]);
  }
  for (int j = 0; j < 3; ++j) EXPECT_FALSE(m->jnt_limited[j]);
  // Touch sites: hidden spheres of radius 0.05 at the toe and heel.
  for (int s = 0; s < 2; ++s) {
    EXPECT_EQ(m->site_type[s], mjGEOM_SPHERE);
    EXPECT_DOUBLE_EQ(m->site_size[3 * s], 0.05);
    EXPECT_EQ(m->site_group[s], 3);
  }
  EXPECT_DOUBLE_EQ(m->site_pos[0], 0.17);
  EXPECT_DOUBLE_EQ(m->site_pos[3], -0.08);
  EXPECT_EQ(m->sensor_type[1], mjSENS_TOUCH);
  EXPECT_EQ(m->sensor_type[2], mjSENS_TOUCH);
}

TEST(Hopper, MassesAndInertiasAreExactCapsules) {
  auto env = make_env("hopper_stand");
  const mjModel* m = env->physics().m;
  const double spec[] = {0, 4.8284, 3.1413, 1.9268, 1.0179, 1.5247};
  double total = 0.0;
  for (int b = 1; b < 6; ++b) {
    EXPECT_NEAR(m->body_mass[b], spec[b], 1e-3 * spec[b]) << b;
    total += m->body_mass[b];
  }
  EXPECT_NEAR(total, 12.439, 1e-3);
  EXPECT_NEAR(m->body_mass[1], kTorsoMass, 1e-9);
  const double shape[][2] = {{0, 0}, {0, 0}, {.065, .075}, {.04, .165}, {.03, .16}, {.04, .125}};
  for (int b = 2; b < 6; ++b) {
    EXPECT_NEAR(m->body_mass[b], capsule_mass(shape[b][0], shape[b][1]), 1e-9) << b;
    const auto want = capsule_inertia(shape[b][0], shape[b][1]);
    const auto got = sorted_body_inertia(m, b);
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(got[k], want[k], 1e-9 * want[2]) << b << "," << k;
  }
}

TEST(Hopper, Cam0InTheWorldTracksTheModelCenterOfMass) {
  auto env = make_env("hopper_hop");
  const mjModel* m = env->physics().m;
  const mjData* d = env->physics().d;
  EXPECT_STREQ(mj_id2name(m, mjOBJ_CAMERA, 0), "cam0");
  EXPECT_EQ(m->cam_mode[0], mjCAMLIGHT_TRACKCOM);
  EXPECT_EQ(m->cam_bodyid[0], 0);
  for (int k = 0; k < 4; ++k) EXPECT_NEAR(m->cam_quat[k], k < 2 ? std::sqrt(0.5) : 0.0, 1e-9);  // euler (90, 0, 0)
  const double offset[] = {-0.00841, -2.8, 0.03610};
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(m->cam_poscom0[k], offset[k], 1e-5);
  set_state(env->physics(), {});
  const double pos[] = {0, -2.8, 0.8}, look[] = {0, 1, 0};
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(d->cam_xpos[k], pos[k], 1e-9);
    EXPECT_NEAR(-d->cam_xmat[3 * k + 2], look[k], 1e-9);
  }
}

TEST(Hopper, HeightUsesCentresOfMass) {
  Env& env = shared_env("hopper_stand");
  set_state(env.physics(), {});
  const mjData* d = env.physics().d;
  EXPECT_NEAR(d->xipos[3 * 1 + 2] - d->xipos[3 * 5 + 2], height_at_qpos0(), 1e-9);
  EXPECT_NEAR(height_at_qpos0(), 0.9789, 1e-4);
}

TEST(Hopper, StandRewardOnHandSetStates) {
  // Upright at qpos0 (height ~0.979 in [0.6, 2]); no control: (4 + 1)/5 = 1.
  EXPECT_NEAR(reward_at("hopper_stand", {}), 1.0, 1e-12);
  // small_control = (4 + mean(1 - u^2 clipped at 0))/5 = (4 + (0.75 + 1 + 1 + 0)/4)/5.
  EXPECT_NEAR(reward_at("hopper_stand", {}, {}, {0.5, 0.0, 0.0, -1.0}), (4.0 + 2.75 / 4.0) / 5.0, 1e-12);
  EXPECT_NEAR(reward_at("hopper_stand", {}, {}, {1.0, 1.0, -1.0, 1.0}), 0.8, 1e-12);
  // Lying horizontal (pitch 90 degrees): height ~0.04 < 0.6, standing 0.
  EXPECT_EQ(reward_at("hopper_stand", {0.0, 0.0, M_PI / 2}), 0.0);
  EXPECT_EQ(reward_at("hopper_stand", {0.0, 0.0, M_PI}), 0.0);  // upside down: negative height
  // Root translation leaves the height alone.
  EXPECT_NEAR(reward_at("hopper_stand", {3.0, -0.9}), 1.0, 1e-12);
}

TEST(Hopper, HopRewardOnHandSetStates) {
  EXPECT_EQ(reward_at("hopper_hop", {}), 0.0);  // linear, v 0.5, margin 1: zero at vx <= 0
  EXPECT_NEAR(reward_at("hopper_hop", {}, {1.5}), 0.75, 1e-12);
  EXPECT_NEAR(reward_at("hopper_hop", {}, {1.0}), 0.5, 1e-12);
  EXPECT_NEAR(reward_at("hopper_hop", {}, {3.0}), 1.0, 1e-12);
  EXPECT_EQ(reward_at("hopper_hop", {0.0, 0.0, M_PI / 2}, {3.0}), 0.0);  // fast but not standing
  // Control does not enter the hop reward.
  EXPECT_NEAR(reward_at("hopper_hop", {}, {1.5}, {1, 1, 1, 1}), 0.75, 1e-12);
}

TEST(Hopper, ObservationLayoutAndTouch) {
  auto env = make_env("hopper_stand");
  const Physics& p = env->physics();
  env->reset(3);
  EXPECT_EQ(env->obs_dim(), 15);
  bool touched = false;
  for (int t = 0; t < 60; ++t) {
    const auto& ts = env->step(std::vector<float>(4, 0.0f));
    ASSERT_EQ(ts.obs.size(), 15u);
    for (int i = 0; i < 6; ++i) ASSERT_EQ(ts.obs[i], p.d->qpos[1 + i]);
    for (int i = 0; i < 7; ++i) ASSERT_EQ(ts.obs[6 + i], p.d->qvel[i]);
    ASSERT_EQ(ts.obs[13], std::log1p(p.d->sensordata[3]));  // toe
    ASSERT_EQ(ts.obs[14], std::log1p(p.d->sensordata[4]));  // heel
    touched = touched || ts.obs[13] > 0.0 || ts.obs[14] > 0.0;
  }
  EXPECT_TRUE(touched) << "the falling hopper should touch the floor within 2.4 s";
  // Starting 1 m up, nothing touches.
  EXPECT_EQ(env->reset(4).obs[13], 0.0);
  EXPECT_EQ(env->last().obs[14], 0.0);
}

TEST(Hopper, ResetDrawsJointsWithinTheirRanges) {
  auto env = make_env("hopper_hop");
  const mjModel* m = env->physics().m;
  const mjData* d = env->physics().d;
  std::vector<double> lo(7, 1e9), hi(7, -1e9);
  for (uint64_t seed = 0; seed < 50; ++seed) {
    env->reset(2000 + seed);
    EXPECT_EQ(d->qpos[0], 0.0);
    EXPECT_EQ(d->qpos[1], 0.0);
    EXPECT_NEAR(d->xpos[3 + 2], 1.0, 1e-12);
    for (int i = 0; i < 7; ++i) EXPECT_EQ(d->qvel[i], 0.0);
    EXPECT_GE(d->qpos[2], -M_PI);
    EXPECT_LE(d->qpos[2], M_PI);
    for (int j = 3; j < 7; ++j) {
      EXPECT_GE(d->qpos[j], m->jnt_range[2 * j]);
      EXPECT_LE(d->qpos[j], m->jnt_range[2 * j + 1]);
    }
    for (int j = 2; j < 7; ++j) {
      lo[j] = std::min(lo[j], d->qpos[j]);
      hi[j] = std::max(hi[j], d->qpos[j]);
    }
  }
  EXPECT_LT(lo[2], -2.0);
  EXPECT_GT(hi[2], 2.0);
  for (int j = 3; j < 7; ++j) EXPECT_GT(hi[j] - lo[j], 0.7 * (m->jnt_range[2 * j + 1] - m->jnt_range[2 * j])) << j;
}

TEST(Hopper, EpisodeIs500AgentSteps) { expect_500_step_episode("hopper_hop"); }

TEST(Hopper, SameSeedSameTrajectory) {
  const auto a = qpos_trajectory("hopper_stand", 7, 40);
  EXPECT_EQ(a, qpos_trajectory("hopper_stand", 7, 40));
  EXPECT_NE(a, qpos_trajectory("hopper_stand", 8, 40));
}

TEST(Hopper, RegisteredNames) {
  for (const char* name : {"hopper_stand", "hopper_hop"}) {
    auto t = make_task(name);
    EXPECT_EQ(t->name(), name);
    EXPECT_EQ(t->domain(), "hopper");
    EXPECT_TRUE(t->traits().white_floor_domain);
    EXPECT_DOUBLE_EQ(t->control_timestep(), 0.02);
  }
}

TEST(Hopper, Camera0SeesTheAgent) { expect_agent_in_view("hopper_stand"); }
