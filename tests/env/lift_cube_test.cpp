// lift_cube against the task description of docs/tasks.md "Manipulation tasks" (scene, reset, reward, grasp check,
// success) and its appendix: hand-placed states give the hand-computed rewards, and a scripted
// reach-close-lift policy reaches the lifting term's maximum and success.
#include <gtest/gtest.h>

#include <cmath>

#include "env/manip/panda.h"
#include "env/tolerance.h"
#include "manip_test_support.h"

using namespace hrssm;
using namespace hrssm::env;
using namespace hrssm::env::manip_test;

namespace {

int cube_body(const Env& e) { return mj_name2id(e.physics().m, mjOBJ_BODY, "cube"); }
int cube_qpos(const Env& e) {
  const mjModel* m = e.physics().m;
  return m->jnt_qposadr[mj_name2id(m, mjOBJ_JOINT, "cube")];
}
std::array<double, 3> cube_pos(const Env& e) {
  const double* p = e.physics().d->xpos + 3 * cube_body(e);
  return {p[0], p[1], p[2]};
}

void place_cube(Env& e, const std::array<double, 3>& pos) {
  double* q = e.physics().d->qpos + cube_qpos(e);
  q[0] = pos[0], q[1] = pos[1], q[2] = pos[2], q[3] = 1, q[4] = q[5] = q[6] = 0;
  mj_forward(e.physics().m, e.physics().d);
}

// Teleports the arm so the TCP (pointing down) is at `pos`, the cube centred between the pads,
// both fingers at `finger` (pressing the cube when < 0.02) with the close-fully command.
void grasp_pose(Env& e, const std::array<double, 3>& pos, double finger) {
  Physics& p = e.physics();
  manip::PandaController c(p.m);
  manip::Pose target = c.tcp_pose(p.d);
  target.pos = pos;
  ASSERT_TRUE(c.set_tcp_target(p.m, p.d, target));
  std::array<double, 9> q{};
  for (int i = 0; i < 7; ++i) q[i] = c.last_solution()[i];
  q[7] = q[8] = finger;
  set_robot_qpos(e, q);
  p.d->ctrl[7] = p.d->ctrl[8] = -0.01;
  place_cube(e, pos);
}

// §4.3 lifting term by hand: 5 * (1 - 0.9 * (|0.3 - z| - 0.025) / 0.28) outside [0.275, 0.325].
double lift_term(double z) {
  const double x = std::max(0.0, std::abs(0.3 - z) - 0.025);
  return 5.0 * std::max(0.0, 1.0 - 0.9 * x / 0.28);
}

// The task's scripted policy (reach open, close, lift to the goal and hold) over one episode.
struct ScriptResult {
  std::vector<double> rewards;
  bool success_at_end = false;
  int first_success = -1;
  double max_cube_z = 0.0;
};

ScriptResult run_lift_script(Env& e) {
  ScriptResult out;
  e.reset();
  std::vector<float> a(7);
  for (int t = 0; t < 100; ++t) {
    EXPECT_TRUE(e.controller().scripted_action(e.physics(), t, a.data()));
    const TimeStep& ts = e.step(a);
    out.rewards.push_back(ts.reward);
    out.max_cube_z = std::max(out.max_cube_z, cube_pos(e)[2]);
    if (ts.success == 1 && out.first_success < 0) out.first_success = t;
    if (ts.is_last) out.success_at_end = ts.success == 1;
  }
  return out;
}

}  // namespace

TEST(LiftCube, RegisteredUnderBothNamesWithTheSpecsTiming) {
  EXPECT_EQ(canonical_task_name("rms_lift_cube"), "lift_cube");
  auto task = make_task("rms_lift_cube");
  EXPECT_EQ(task->name(), "lift_cube");
  EXPECT_EQ(task->traits().time_limit_steps, 100);
  EXPECT_DOUBLE_EQ(task->control_timestep(), 0.05);
  EXPECT_DOUBLE_EQ(task->traits().bisim_reward_scale, 2.0 / 6.5);
  EXPECT_TRUE(task->traits().has_success);
  float a[7];
  EXPECT_FALSE(make_task("cartpole_swingup")->controller().scripted_action(Physics{}, 0, a));  // DMC: no script
}

TEST(LiftCube, ResetIsDeterministicAndPaysTheReachingTermOnly) {
  // Appendix: the reward at reset before contact is ~0.9998; d = 0.0227 (§4.2).
  auto e = make_manip_env("lift_cube", 3);
  e->reset();
  const auto cube = cube_pos(*e);
  EXPECT_NEAR(cube[2], 0.02, 1e-9);
  EXPECT_NEAR(dist(cube, tcp(*e)), 0.0227, 3e-4);
  const double r = e->task().reward(e->physics());
  const double d = dist(cube, tcp(*e));
  const double expected = 1.0 / (1.0 + std::pow(3.0 * (d - 0.02) / 0.615731, 2));
  EXPECT_NEAR(r, expected, 1e-9);
  EXPECT_NEAR(r, 0.9998, 1e-4);
  auto other = make_manip_env("lift_cube", 99);
  other->reset();
  for (int i = 0; i < e->physics().m->nq; ++i) EXPECT_DOUBLE_EQ(other->physics().d->qpos[i], e->physics().d->qpos[i]);
}

TEST(LiftCube, ContactForceSignOfACubeRestingOnTheGround) {
  // §4.4 [rec]: verify the sign convention. The ground pushes the resting cube up by m g.
  auto e = make_manip_env("lift_cube");
  e->reset();
  place_cube(*e, {0.3, 0.3, 0.02});
  for (int k = 0; k < 10; ++k) e->step(std::vector<float>{0, 0, 0, 0, 0, 0, 1});
  double f[3];
  manip::ManipTask::contact_force_on(e->physics(), cube_body(*e), 0, f);
  EXPECT_NEAR(f[2], 0.064 * 9.81, 0.02);
  EXPECT_NEAR(f[0], 0.0, 1e-3);
  manip::ManipTask::contact_force_on(e->physics(), 0, cube_body(*e), f);
  EXPECT_NEAR(f[2], -0.064 * 9.81, 0.02);
}

TEST(LiftCube, TcpAtTheCubeWithOpenFingersPaysReachingOnly) {
  auto e = make_manip_env("lift_cube");
  e->reset();
  place_cube(*e, tcp(*e));  // d = 0: reaching 1; g = 0.08: gripping 0; no contact: no lift
  EXPECT_NEAR(e->task().reward(e->physics()), 1.0, 1e-12);
  // Fingers at 0.025 each (g = 0.05): gripping 0.5 (1 - 45 (0.05 - 0.04)) = 0.275.
  std::array<double, 9> q = manip::kQposLow;
  q[7] = q[8] = 0.025;
  set_robot_qpos(*e, q);
  place_cube(*e, tcp(*e));
  EXPECT_NEAR(e->task().reward(e->physics()), 1.0 + 0.5 * (1.0 - 45.0 * 0.01), 1e-9);
}

TEST(LiftCube, GraspedCubeAtTheGoalPaysTheMaximum) {
  auto e = make_manip_env("lift_cube");
  e->reset();
  grasp_pose(*e, {0.0, 0.0, 0.3}, 0.0195);  // each pad presses 0.5 mm into the cube
  const auto& task = manip_task(*e);
  ASSERT_TRUE(task.check_grasp(e->physics(), cube_body(*e)));
  EXPECT_NEAR(e->task().reward(e->physics()), 6.5, 1e-9);  // 1 + 0.5 + 5
  grasp_pose(*e, {0.0, 0.0, 0.22}, 0.0195);
  ASSERT_TRUE(task.check_grasp(e->physics(), cube_body(*e)));
  EXPECT_NEAR(e->task().reward(e->physics()), 1.5 + 5 * 0.82321, 1e-4);
  EXPECT_NEAR(lift_term(0.22), 5 * 0.82321, 1e-4);
  // The same state without the squeeze (fingers 1 mm off the faces): no grasp, no lift term.
  grasp_pose(*e, {0.0, 0.0, 0.22}, 0.021);
  EXPECT_FALSE(task.check_grasp(e->physics(), cube_body(*e)));
  EXPECT_NEAR(e->task().reward(e->physics()), 1.0 + 0.5 * (1.0 - 45.0 * 0.002), 1e-9);
}

TEST(LiftCube, ScriptedReachCloseLiftSucceeds) {
  auto e = make_manip_env("lift_cube");
  const ScriptResult r = run_lift_script(*e);
  double ret = 0.0;
  for (double x : r.rewards) ret += x;
  EXPECT_GT(r.max_cube_z, 0.275);  // inside the lifting term's maximum region [0.275, 0.325]
  EXPECT_GE(r.first_success, 0);
  EXPECT_TRUE(r.success_at_end);
  EXPECT_GT(r.rewards.back(), 6.4);  // held at the goal: ~1 + 0.5 + 5
  EXPECT_GT(ret, 350.0);
  std::printf("lift_cube scripted: return %.1f, first success at step %d, max cube z %.3f\n", ret,
              r.first_success, r.max_cube_z);
}

TEST(LiftCube, ZeroActionIsNotAPassiveBaseline) {
  // §4.3: a = 0 closes the fingers to 0.015, which touches the cube's faces.
  auto e = make_manip_env("lift_cube");
  e->reset();
  for (int k = 0; k < 20; ++k) e->step(std::vector<float>(7, 0.f));
  const auto& c = manip_task(*e).panda_controller();
  const double q1 = e->physics().d->qpos[c.qpos_adr(7)];
  EXPECT_GT(q1, 0.017);  // stopped by the cube (2 cm half width), not at the 0.015 target
  EXPECT_EQ(e->last().success, 0);
}
