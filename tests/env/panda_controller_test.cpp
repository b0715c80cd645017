// The Panda model and the pd_ee_delta_pose controller against the ManiSkill reference's kinematics,
// controller and acceptance checks (docs/tasks.md "Manipulation tasks").
#include <gtest/gtest.h>

#include <cmath>

#include "env/manip/panda.h"
#include "manip_test_support.h"

using namespace hrssm;
using namespace hrssm::env;
using namespace hrssm::env::manip_test;
using manip::PandaController;
using manip::Pose;

namespace {

// Angle (rad) between two unit quaternions.
double quat_angle(const std::array<double, 4>& a, const std::array<double, 4>& b) {
  const double dot = std::abs(a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3]);
  return 2.0 * std::acos(std::min(1.0, dot));
}

// A lift_cube env with the arm in the free-space QPOS_HIGH pose (the cube stays on the ground,
// 20 cm below the fingers).
std::unique_ptr<Env> free_space_env() {
  auto e = make_manip_env("lift_cube");
  e->reset();
  set_robot_qpos(*e, manip::kQposHigh);
  return e;
}

}  // namespace

TEST(Panda, ForwardKinematicsOfTheResetPoses) {
  // Appendix: QPOS_LOW puts the TCP at (-0.0220, 0, 0.0145), QPOS_HIGH at (0, 0, 0.2198), both
  // pointing down with quaternion (0, 1, 0, 0); the finger link origins are 0.08 apart.
  auto e = make_manip_env("lift_cube");
  e->reset();
  const auto& task = manip_task(*e);
  auto t = tcp(*e);
  EXPECT_NEAR(t[0], -0.0220, 2e-4);
  EXPECT_NEAR(t[1], 0.0, 1e-9);
  EXPECT_NEAR(t[2], 0.0145, 2e-4);
  const Pose pose = task.panda_controller().tcp_pose(e->physics().d);
  EXPECT_LT(quat_angle(pose.quat, {0, 1, 0, 0}), 1e-6);
  const double* l = task.left_finger_pos(e->physics());
  const double* r = task.right_finger_pos(e->physics());
  EXPECT_NEAR(l[1], -0.04, 1e-6);  // the left finger is on world -y (§2.2)
  EXPECT_NEAR(r[1], 0.04, 1e-6);
  EXPECT_NEAR(l[2], 0.0595, 2e-4);
  set_robot_qpos(*e, manip::kQposHigh);
  t = tcp(*e);
  EXPECT_NEAR(t[0], 0.0, 2e-4);
  EXPECT_NEAR(t[2], 0.2198, 2e-4);
}

TEST(Panda, ModelHasTheSpecsMassesGainsAndTiming) {
  auto e = make_manip_env("lift_cube");
  const mjModel* m = e->physics().m;
  EXPECT_EQ(e->action_dim(), 7);
  EXPECT_EQ(e->n_sub_steps(), 25);  // §1: 20 Hz control on 500 Hz physics
  EXPECT_DOUBLE_EQ(m->opt.timestep, 0.002);
  EXPECT_EQ(m->nu, 9);
  const int link1 = mj_name2id(m, mjOBJ_BODY, "panda_link1");
  EXPECT_NEAR(m->body_mass[link1], 4.970684, 1e-9);
  const int hand = mj_name2id(m, mjOBJ_BODY, "panda_hand");
  EXPECT_NEAR(m->body_mass[hand], 0.73, 1e-9);
  const int cube = mj_name2id(m, mjOBJ_BODY, "cube");
  EXPECT_NEAR(m->body_mass[cube], 0.064, 1e-9);  // §4.1: density 1000, 4 cm edge
  for (int a = 0; a < 9; ++a) {
    EXPECT_DOUBLE_EQ(m->actuator_gainprm[a * mjNGAIN], 1000.0);  // §3.3 Kp
    EXPECT_DOUBLE_EQ(m->actuator_forcerange[2 * a + 1], 100.0);  // force limit
    EXPECT_DOUBLE_EQ(m->dof_damping[m->jnt_dofadr[m->actuator_trnid[2 * a]]], 100.0);  // Kd
  }
  // The left fingertip pad: full size (0.0175, 0.0152, 0.0185) at (0, 0.00758, 0.04525).
  const int lf = mj_name2id(m, mjOBJ_BODY, "panda_leftfinger");
  int pads = 0;
  for (int g = 0; g < m->ngeom; ++g) {
    if (m->geom_bodyid[g] != lf) continue;
    ++pads;
    if (std::abs(m->geom_pos[3 * g + 2] - 0.04525) < 1e-9) {
      EXPECT_NEAR(m->geom_size[3 * g + 1], 0.0076, 1e-9);
      EXPECT_NEAR(m->geom_pos[3 * g + 1], 0.00758, 1e-9);
    }
  }
  EXPECT_EQ(pads, 4);
}

TEST(PandaController, ActionTargetsFollowTheTcpFrame) {
  // Appendix: from QPOS_HIGH, a[2] = +1 targets 0.1 m DOWN (TCP z points down), a[0] = +1 moves
  // +0.1 m in world x, a[1] = +1 moves -0.1 m in world y; rotations are capped at 0.1 rad.
  auto e = free_space_env();
  const auto& c = manip_task(*e).panda_controller();
  const Pose cur = c.tcp_pose(e->physics().d);
  const float down[7] = {0, 0, 1, 0, 0, 0, 0};
  Pose t = c.delta_target(cur, down);
  EXPECT_NEAR(t.pos[0], cur.pos[0], 1e-9);
  EXPECT_NEAR(t.pos[2], cur.pos[2] - 0.1, 1e-9);
  EXPECT_NEAR(t.pos[2], 0.1198, 2e-4);
  const float x[7] = {1, 0, 0, 0, 0, 0, 0};
  EXPECT_NEAR(c.delta_target(cur, x).pos[0], cur.pos[0] + 0.1, 1e-9);
  const float y[7] = {0, 1, 0, 0, 0, 0, 0};
  EXPECT_NEAR(c.delta_target(cur, y).pos[1], cur.pos[1] - 0.1, 1e-9);
  const float big_rot[7] = {0, 0, 0, 3, 4, 0, 0};  // norm 5 -> normalised -> 0.1 rad
  EXPECT_NEAR(quat_angle(c.delta_target(cur, big_rot).quat, cur.quat), 0.1, 1e-9);
  const float small_rot[7] = {0, 0, 0, 0, 0, 0.5f, 0};
  EXPECT_NEAR(quat_angle(c.delta_target(cur, small_rot).quat, cur.quat), 0.05, 1e-9);
}

TEST(PandaController, PlusXMovesTheTcpByTenCentimetresInTheGripperFrame) {
  auto e = free_space_env();
  Physics& p = e->physics();
  PandaController c(p.m);
  const Pose start = c.tcp_pose(p.d);
  const float plus_x[7] = {1, 0, 0, 0, 0, 0, 1};
  ASSERT_TRUE(c.set_action(p.m, p.d, plus_x));
  EXPECT_LT(c.last_error(), 1e-4);
  EXPECT_LE(c.last_iterations(), 10);
  // The targets are held (no new action) for 1 s: the TCP settles 0.1 m along the gripper's x.
  auto& task = const_cast<manip::ManipTask&>(manip_task(*e));
  for (int k = 0; k < 20; ++k) task.advance(p, e->n_sub_steps());
  const Pose end = c.tcp_pose(p.d);
  double R[9];
  mju_quat2Mat(R, start.quat.data());
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(end.pos[k] - start.pos[k], 0.1 * R[3 * k], 2e-3) << "axis " << k;
  EXPECT_LT(quat_angle(end.quat, start.quat), 0.01);
}

TEST(PandaController, TheArmLagsBehindItsTarget) {
  // Kd/Kp = 0.1 s, and the 100 N m force limit binds for a 0.1 m step (§3.3): one 0.05 s control
  // step covers a small part of the delta, ten steps (0.5 s) most of it.
  auto e = free_space_env();
  Physics& p = e->physics();
  PandaController c(p.m);
  const auto before = tcp(*e);
  const float plus_x[7] = {1, 0, 0, 0, 0, 0, 1};
  ASSERT_TRUE(c.set_action(p.m, p.d, plus_x));
  auto& task = const_cast<manip::ManipTask&>(manip_task(*e));
  task.advance(p, e->n_sub_steps());
  const double one_step = tcp(*e)[0] - before[0];
  EXPECT_GT(one_step, 0.0);
  EXPECT_LT(one_step, 0.05);
  for (int k = 1; k < 10; ++k) task.advance(p, e->n_sub_steps());
  EXPECT_GT(tcp(*e)[0] - before[0], 0.08);
}

TEST(PandaController, ZeroActionHoldsThePoseFor100Steps) {
  // Stated tolerance: 2 mm and 0.01 rad after 100 control steps (5 s) of a = 0 (fingers at 0.015).
  auto e = free_space_env();
  const auto& c = manip_task(*e).panda_controller();
  const Pose start = c.tcp_pose(e->physics().d);
  std::vector<float> zero(7, 0.f);
  for (int k = 0; k < 100; ++k) {
    e->step(zero);
    ASSERT_TRUE(manip_task(*e).last_ik_ok()) << "step " << k;
  }
  const Pose end = c.tcp_pose(e->physics().d);
  EXPECT_LT(dist({end.pos[0], end.pos[1], end.pos[2]}, {start.pos[0], start.pos[1], start.pos[2]}), 2e-3);
  EXPECT_LT(quat_angle(end.quat, start.quat), 0.01);
}

TEST(PandaController, UnreachableTargetHoldsStill) {
  auto e = free_space_env();
  Physics& p = e->physics();
  PandaController c(p.m);
  const Pose start = c.tcp_pose(p.d);
  Pose far = start;
  far.pos = {1.5, 0.0, 0.6};  // 2.1 m from the base: beyond the arm's ~0.86 m reach
  EXPECT_FALSE(c.set_tcp_target(p.m, p.d, far));
  EXPECT_GT(c.last_error(), 0.5);
  for (int i = 0; i < 7; ++i) EXPECT_DOUBLE_EQ(p.d->ctrl[i], p.d->qpos[c.qpos_adr(i)]);
  auto& task = const_cast<manip::ManipTask&>(manip_task(*e));
  for (int k = 0; k < 20; ++k) task.advance(p, e->n_sub_steps());
  const Pose end = c.tcp_pose(p.d);
  EXPECT_LT(dist({end.pos[0], end.pos[1], end.pos[2]}, {start.pos[0], start.pos[1], start.pos[2]}), 1e-3);
}

TEST(PandaController, GripperTargetsMapToFingerPositions) {
  // §3.1: a[6] = -1, 0, +1 -> targets -0.01, 0.015, 0.04 m; -1 squeezes against the 0 limit.
  EXPECT_DOUBLE_EQ(PandaController::gripper_target(-1.0), -0.01);
  EXPECT_DOUBLE_EQ(PandaController::gripper_target(0.0), 0.015);
  EXPECT_DOUBLE_EQ(PandaController::gripper_target(1.0), 0.04);
  const std::array<std::pair<float, double>, 3> cases{{{-1.f, 0.0}, {0.f, 0.015}, {1.f, 0.04}}};
  for (const auto& [a6, expected] : cases) {
    auto e = free_space_env();
    for (int k = 0; k < 20; ++k) e->step(std::vector<float>{0, 0, 0, 0, 0, 0, a6});
    const auto& c = manip_task(*e).panda_controller();
    const double* q = e->physics().d->qpos;
    EXPECT_NEAR(q[c.qpos_adr(7)], expected, 1e-3) << "a6 " << a6;
    EXPECT_NEAR(q[c.qpos_adr(8)], expected, 1e-3) << "a6 " << a6;
  }
}
