// cheetah_run against docs/tasks.md §2.2 and closed forms.
#include <gtest/gtest.h>

#include <cmath>

#include "env/env.h"
#include "task_checks.h"

using namespace hrssm;
using namespace hrssm::env;
using namespace hrssm::env::testing;

namespace {

double reward_at(const std::vector<double>& qpos, const std::vector<double>& qvel) {
  Env& env = shared_env("cheetah_run");
  set_state(env.physics(), qpos, qvel);
  return env.task().reward(env.physics());
}

// The reset of 2.2 written out: hinge draws in joint order, then 200 (mj_step2, mj_step1) passes
// starting from the kinematics of qpos0 (no forward after the draws), then time = 0.
std::vector<double> reference_reset(Physics& p, uint64_t seed, bool forward_after_draws) {
  mj_resetData(p.m, p.d);
  p.forward_without_actuation();
  Rng rng(seed);
  for (int j = 3; j < 9; ++j) p.d->qpos[j] = rng.uniform(p.m->jnt_range[2 * j], p.m->jnt_range[2 * j + 1]);
  if (forward_after_draws) mj_forward(p.m, p.d);
  for (int i = 0; i < 200; ++i) {
    mj_step2(p.m, p.d);
    mj_step1(p.m, p.d);
  }
  p.d->time = 0.0;
  p.forward_without_actuation();
  return std::vector<double>(p.d->qpos, p.d->qpos + p.m->nq);
}

}  // namespace

TEST(Cheetah, ModelStructureAndQposOrder) {
  auto env = make_env("cheetah_run");
  const mjModel* m = env->physics().m;
  EXPECT_EQ(m->nbody, 8);
  EXPECT_EQ(m->njnt, 9);
  EXPECT_EQ(m->nq, 9);
  EXPECT_EQ(m->nu, 6);
  EXPECT_EQ(m->ngeom, 9);
  EXPECT_EQ(m->nmat, 13);
  EXPECT_EQ(joint_names(m), (std::vector<std::string>{"rootx", "rootz", "rooty", "bthigh", "bshin", "bfoot",
                                                      "fthigh", "fshin", "ffoot"}));
  EXPECT_DOUBLE_EQ(m->opt.timestep, 0.01);
  EXPECT_EQ(env->n_sub_steps(), 1);
  EXPECT_DOUBLE_EQ(m->stat.extent, 2.0);
  EXPECT_DOUBLE_EQ(m->stat.center[2], 0.7);
  const double deg = M_PI / 180.0;
  const double lo[] = {-30, -50, -230, -57, -70, -28}, hi[] = {60, 50, 50, 0.4, 50, 28};
  const double stiffness[] = {240, 180, 120, 180, 120, 60}, damping[] = {6, 4.5, 3, 4.5, 3, 1.5};
  const double gear[] = {120, 90, 60, 90, 60, 30};
  for (int k = 0; k < 6; ++k) {
    const int j = 3 + k;
    EXPECT_TRUE(m->jnt_limited[j]);
    EXPECT_NEAR(m->jnt_range[2 * j], lo[k] * deg, 1e-12);
    EXPECT_NEAR(m->jnt_range[2 * j + 1], hi[k] * deg, 1e-12);
    EXPECT_DOUBLE_EQ(m->jnt_stiffness[j], stiffness[k]);
    EXPECT_DOUBLE_EQ(m->dof_damping[j], damping[k]);
    EXPECT_DOUBLE_EQ(m->dof_armature[j], 0.1);
    EXPECT_EQ(m->qpos_spring[j], 0.0);
    EXPECT_DOUBLE_EQ(m->actuator_gear[6 * k], gear[k]);
  }
  for (int j = 0; j < 3; ++j) {
    EXPECT_FALSE(m->jnt_limited[j]);
    EXPECT_EQ(m->jnt_stiffness[j], 0.0);
    EXPECT_EQ(m->dof_damping[j], 0.0);
    EXPECT_EQ(m->dof_armature[j], 0.0);
  }
  // Body geoms: friction 0.4, all colliding; ground friction 1.
  EXPECT_DOUBLE_EQ(m->geom_friction[0], 1.0);
  for (int g = 1; g < m->ngeom; ++g) {
    EXPECT_DOUBLE_EQ(m->geom_friction[3 * g], 0.4);
    EXPECT_EQ(m->geom_conaffinity[g], 1);
  }
}

TEST(Cheetah, MassesAreCapsuleVolumesScaledTo14Kg) {
  auto env = make_env("cheetah_run");
  const mjModel* m = env->physics().m;
  const double spec[] = {0, 6.2502, 1.5435, 1.5875, 1.0954, 1.4381, 1.2008, 0.8845};
  double total = 0.0;
  for (int b = 1; b < 8; ++b) {
    EXPECT_NEAR(m->body_mass[b], spec[b], 1e-3 * spec[b]) << b;
    total += m->body_mass[b];
  }
  EXPECT_NEAR(total, 14.0, 1e-9);
  // Closed form: radius 0.046; half-lengths of each body's capsules (torso also has the head).
  const double r = 0.046;
  const double half[] = {0, 0.5, 0.145, 0.15, 0.094, 0.133, 0.106, 0.07};
  double volume = capsule_volume(r, 0.15);  // head
  for (int b = 1; b < 8; ++b) volume += capsule_volume(r, half[b]);
  const double scale = 14.0 / (1000.0 * volume);
  EXPECT_NEAR(m->body_mass[1], scale * (capsule_mass(r, 0.5) + capsule_mass(r, 0.15)), 1e-9);
  for (int b = 2; b < 8; ++b) {
    EXPECT_NEAR(m->body_mass[b], scale * capsule_mass(r, half[b]), 1e-9) << b;
    const auto want = capsule_inertia(r, half[b], scale);
    const auto got = sorted_body_inertia(m, b);
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(got[k], want[k], 1e-9 * want[2]) << b << "," << k;
  }
}

TEST(Cheetah, SideCameraTracksTheCenterOfMass) {
  auto env = make_env("cheetah_run");
  const mjModel* m = env->physics().m;
  const mjData* d = env->physics().d;
  EXPECT_STREQ(mj_id2name(m, mjOBJ_CAMERA, 0), "side");
  EXPECT_EQ(m->cam_mode[0], mjCAMLIGHT_TRACKCOM);
  EXPECT_EQ(m->cam_bodyid[0], mj_name2id(m, mjOBJ_BODY, "torso"));
  for (int k = 0; k < 4; ++k) EXPECT_NEAR(m->cam_quat[k], k < 2 ? std::sqrt(0.5) : 0.0, 1e-9);
  const double offset[] = {-0.03777, -3.0, 0.14897};
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(m->cam_poscom0[k], offset[k], 1e-5);
  set_state(env->physics(), {});
  const double pos[] = {0, -3, 0.7}, look[] = {0, 1, 0};
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(d->cam_xpos[k], pos[k], 1e-9);
    EXPECT_NEAR(-d->cam_xmat[3 * k + 2], look[k], 1e-9);
  }
}

TEST(Cheetah, RewardIsClippedForwardSpeedOverTen) {
  // A pure x translation moves the CoM at the root velocity.
  EXPECT_NEAR(reward_at({}, {5.0}), 0.5, 1e-12);
  EXPECT_NEAR(reward_at({}, {2.5}), 0.25, 1e-12);
  EXPECT_NEAR(reward_at({}, {10.0}), 1.0, 1e-12);
  EXPECT_NEAR(reward_at({}, {14.0}), 1.0, 1e-12);
  EXPECT_EQ(reward_at({}, {-3.0}), 0.0);
  EXPECT_EQ(reward_at({}, {}), 0.0);
  EXPECT_EQ(reward_at({}, {0.0, 4.0}), 0.0);  // vertical speed does not count
  // Pose does not matter, only the CoM velocity.
  EXPECT_NEAR(reward_at({1.0, -0.1, 0.2, 0.3, -0.2, 0.1, -0.5, 0.2, 0.1}, {6.0}), 0.6, 1e-12);
}

TEST(Cheetah, ResetDrawsHingesThenSettles200StepsFromStaleKinematics) {
  auto env = make_env("cheetah_run");
  Physics& p = env->physics();
  auto task = make_task("cheetah_run");
  task->bind(p.m);
  for (uint64_t seed : {3u, 17u}) {
    const auto want = reference_reset(p, seed, false);
    const auto other_order = reference_reset(p, seed, true);
    mj_resetData(p.m, p.d);
    p.forward_without_actuation();
    Rng rng(seed);
    task->initialize_episode(p, rng);
    p.forward_without_actuation();
    EXPECT_EQ(p.d->time, 0.0);
    const std::vector<double> got(p.d->qpos, p.d->qpos + p.m->nq);
    EXPECT_EQ(got, want) << seed;
    EXPECT_NE(got, other_order) << "the stale first step should be observable";
  }
}

TEST(Cheetah, ResetEndsSettledOnTheGround) {
  auto env = make_env("cheetah_run");
  const mjData* d = env->physics().d;
  std::vector<double> bthigh;
  for (uint64_t seed = 0; seed < 10; ++seed) {
    const auto& ts = env->reset(500 + seed);
    EXPECT_EQ(d->time, 0.0);
    double max_speed = 0.0;
    for (int i = 0; i < 9; ++i) max_speed = std::max(max_speed, std::abs(d->qvel[i]));
    EXPECT_LT(max_speed, 0.5) << seed;                // two seconds of settling
    EXPECT_GT(d->xpos[3 + 2], 0.4);                   // the torso rests on its legs,
    EXPECT_LT(d->xpos[3 + 2], 0.8);                   // below its 0.7 m start plus a little
    EXPECT_EQ(ts.obs[0], d->qpos[1]);                 // observation starts at rootz
    bthigh.push_back(d->qpos[3]);
  }
  EXPECT_GT(*std::max_element(bthigh.begin(), bthigh.end()) - *std::min_element(bthigh.begin(), bthigh.end()), 1e-3);
}

TEST(Cheetah, ObservationLayout) {
  Env& env = shared_env("cheetah_run");
  Physics& p = env.physics();
  set_state(p, {9, 1, 2, 3, 4, 5, 6, 7, 8}, {11, 12, 13, 14, 15, 16, 17, 18, 19});
  std::vector<double> obs;
  env.task().observe(p, obs);
  ASSERT_EQ(obs.size(), 17u);
  EXPECT_EQ(env.obs_dim(), 17);
  for (int i = 0; i < 8; ++i) EXPECT_EQ(obs[i], i + 1.0);  // qpos[1:], rootx dropped
  for (int i = 0; i < 9; ++i) EXPECT_EQ(obs[8 + i], 11.0 + i);
}

TEST(Cheetah, EpisodeIs500AgentSteps) { expect_500_step_episode("cheetah_run"); }

TEST(Cheetah, SameSeedSameTrajectory) {
  const auto a = qpos_trajectory("cheetah_run", 7, 40);
  EXPECT_EQ(a, qpos_trajectory("cheetah_run", 7, 40));
  EXPECT_NE(a, qpos_trajectory("cheetah_run", 8, 40));
}

TEST(Cheetah, RegisteredName) {
  auto t = make_task("dmc_cheetah_run");
  EXPECT_EQ(t->name(), "cheetah_run");
  EXPECT_EQ(t->domain(), "cheetah");
  EXPECT_TRUE(t->traits().white_floor_domain);
  EXPECT_DOUBLE_EQ(t->control_timestep(), 0.01);
}

TEST(Cheetah, Camera0SeesTheAgent) { expect_agent_in_view("cheetah_run"); }
