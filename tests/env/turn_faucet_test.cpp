// turn_faucet against the task description of docs/tasks.md "Manipulation tasks" (faucet, reset, reward, success)
// and its appendix: hand-placed handle angles give the hand-computed rewards, and a scripted
// push turns the handle past its target.
#include <gtest/gtest.h>

#include <cmath>

#include "env/manip/panda.h"
#include "manip_test_support.h"

using namespace hrssm;
using namespace hrssm::env;
using namespace hrssm::env::manip_test;

namespace {

constexpr double kTarget = 0.9 * M_PI / 2;  // 1.41372 with the [0, pi/2] hinge (appendix)
constexpr int kAngleObs = 21, kDeltaObs = 23, kDistanceObs = 24;  // after robot qpos, qvel, TCP

int handle_qpos(const Env& e) {
  const mjModel* m = e.physics().m;
  return m->jnt_qposadr[mj_name2id(m, mjOBJ_JOINT, "faucet_handle")];
}
double handle_angle(const Env& e) { return e.physics().d->qpos[handle_qpos(e)]; }

void set_handle(Env& e, double angle) {
  e.physics().d->qpos[handle_qpos(e)] = angle;
  mj_forward(e.physics().m, e.physics().d);
}

std::vector<double> observe(const Env& e) {
  std::vector<double> obs;
  e.task().observe(e.physics(), obs);
  return obs;
}

// The task's scripted push over one episode.
struct PushResult {
  double ret = 0.0;
  double final_angle = 0.0;
  int first_success = -1;
  bool success_at_end = false;
};

PushResult run_push_script(Env& e) {
  PushResult out;
  e.reset();
  std::vector<float> a(7);
  for (int t = 0; t < 100; ++t) {
    EXPECT_TRUE(e.controller().scripted_action(e.physics(), t, a.data()));
    const TimeStep& ts = e.step(a);
    out.ret += ts.reward;
    if (ts.success == 1 && out.first_success < 0) out.first_success = t;
    if (ts.is_last) out.success_at_end = ts.success == 1;
  }
  out.final_angle = handle_angle(e);
  return out;
}

}  // namespace

TEST(TurnFaucet, RegisteredUnderBothNamesWithTheSpecsTiming) {
  EXPECT_EQ(canonical_task_name("rms_turn_faucet"), "turn_faucet");
  auto task = make_task("rms_turn_faucet");
  EXPECT_EQ(task->traits().time_limit_steps, 100);
  EXPECT_DOUBLE_EQ(task->traits().bisim_reward_scale, 0.2);
  auto e = make_manip_env("turn_faucet");
  EXPECT_EQ(e->action_dim(), 7);
  EXPECT_NEAR(e->reset_info()["target_angle"].get<double>(), 1.41372, 1e-5);
  // §5.1: handle density 8000: lever 0.1 x 0.02 x 0.012 plus hub 0.03 x 0.03 x 0.012.
  const mjModel* m = e->physics().m;
  const int h = mj_name2id(m, mjOBJ_BODY, "faucet_handle");
  EXPECT_NEAR(m->body_mass[h], 8000 * (0.1 * 0.02 * 0.012 + 0.03 * 0.03 * 0.012), 1e-9);
  const int j = mj_name2id(m, mjOBJ_JOINT, "faucet_handle");
  EXPECT_DOUBLE_EQ(m->dof_damping[m->jnt_dofadr[j]], 2.0);
}

TEST(TurnFaucet, ResetStartsAtQposHighWithTheHandleOff) {
  auto e = make_manip_env("turn_faucet");
  e->reset();
  const auto t = tcp(*e);
  EXPECT_NEAR(t[0], 0.0, 2e-4);  // appendix: (0, 0, 0.2198)
  EXPECT_NEAR(t[2], 0.2198, 2e-4);
  EXPECT_DOUBLE_EQ(handle_angle(*e), 0.0);
  const auto obs = observe(*e);
  EXPECT_NEAR(obs[kDeltaObs], kTarget, 1e-9);
  // D: the fingertips (bottom at TCP z - 0.00925) hang ~14 cm above the lever (top z 0.066).
  EXPECT_GT(obs[kDistanceObs], 0.12);
  EXPECT_LT(obs[kDistanceObs], 0.17);
  // Appendix: at reset r2 = 3 (1 - tanh 2.82744) = 0.0209; no turn yet (Delta = Delta_prev).
  const double r1 = 1.0 - std::tanh(5.0 * obs[kDistanceObs]);
  EXPECT_NEAR(e->task().reward(e->physics()), r1 + 0.0209, 1e-4);
}

TEST(TurnFaucet, HandPlacedAnglesPayTheHandComputedReward) {
  auto e = make_manip_env("turn_faucet");
  e->reset();  // Delta_prev = 1.41372
  // Appendix: a step that turned the handle 0.1 rad closer pays
  // (1 - tanh 5D) + 3 (1 - tanh 2 Delta) + 5 tanh 0.2.
  set_handle(*e, 0.1);
  const double d = observe(*e)[kDistanceObs];
  const double delta = kTarget - 0.1;
  const double expected = (1 - std::tanh(5 * d)) + 3 * (1 - std::tanh(2 * delta)) + 5 * std::tanh(0.2);
  EXPECT_NEAR(e->task().reward(e->physics()), expected, 1e-9);
  EXPECT_NEAR(5 * std::tanh(0.2), 0.9869, 1e-4);
  EXPECT_EQ(e->task().success(e->physics()), false);
  // Past the target: exactly 10, and success.
  set_handle(*e, 1.42);
  EXPECT_DOUBLE_EQ(e->task().reward(e->physics()), 10.0);
  EXPECT_TRUE(e->task().success(e->physics()));
  // At the target exactly (Delta = 0): not yet a success; s = +1 so the progress term is
  // 5 tanh(2 (0 - 1.41372)), negative.
  set_handle(*e, kTarget);
  const double d0 = observe(*e)[kDistanceObs];
  EXPECT_NEAR(e->task().reward(e->physics()), (1 - std::tanh(5 * d0)) + 3.0 + 5 * std::tanh(2 * (0 - kTarget)), 1e-9);
}

TEST(TurnFaucet, FingersOnTheLeverMakeTheDistanceTermNearOne) {
  auto e = make_manip_env("turn_faucet");
  e->reset();
  // Teleport the closed fingers next to the lever's off side (its -x half lies at world x 0..0.1).
  Physics& p = e->physics();
  manip::PandaController c(p.m);
  manip::Pose target = c.tcp_pose(p.d);
  target.pos = {0.03, 0.0 + 0.01 + 0.0152 + 0.001, 0.06};
  ASSERT_TRUE(c.set_tcp_target(p.m, p.d, target));
  std::array<double, 9> q{};
  for (int i = 0; i < 7; ++i) q[i] = c.last_solution()[i];
  set_robot_qpos(*e, q);  // fingers at 0 (closed)
  const double d = observe(*e)[kDistanceObs];
  EXPECT_LT(d, 0.006);  // ~1 mm gap plus the point-sampling spacing
  EXPECT_GT(1.0 - std::tanh(5 * d), 0.97);
}

TEST(TurnFaucet, PointCloudsAreDrawnFromTheEpisodeSeed) {
  auto a = make_manip_env("turn_faucet", 1), b = make_manip_env("turn_faucet", 1), c = make_manip_env("turn_faucet", 2);
  a->reset(), b->reset(), c->reset();
  EXPECT_DOUBLE_EQ(observe(*a)[kDistanceObs], observe(*b)[kDistanceObs]);
  EXPECT_NE(observe(*a)[kDistanceObs], observe(*c)[kDistanceObs]);
}

TEST(TurnFaucet, ScriptedPushTurnsTheFaucetToSuccess) {
  auto e = make_manip_env("turn_faucet");
  const PushResult r = run_push_script(*e);
  std::printf("turn_faucet scripted: return %.1f, first success at step %d, final angle %.3f\n", r.ret,
              r.first_success, r.final_angle);
  EXPECT_GE(r.first_success, 0);
  EXPECT_TRUE(r.success_at_end);
  EXPECT_GT(r.final_angle, kTarget);
  EXPECT_GT(r.ret, 300.0);
}
