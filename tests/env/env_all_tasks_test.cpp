// Properties every task must have, checked over the whole registry.
#include <gtest/gtest.h>

#include <cmath>

#include "common/rng.h"
#include "env/env.h"
#include "env/env_pool.h"

using namespace hrssm;
using namespace hrssm::env;

namespace {

EnvConfig physics_only() {
  EnvConfig c;
  c.render = false;
  return c;
}

std::vector<float> random_action(Rng& rng, int n) {
  std::vector<float> a(n);
  for (auto& x : a) x = static_cast<float>(rng.uniform(-1.5, 1.5));  // beyond the bounds: clipped
  return a;
}

// Per-control-step reward range of each task: [0, 1] for DMC; the manipulation tasks return the
// reference's raw dense rewards (maniskill-tasks.md §4.3: [0, 6.5]; §5.3: (-5, 9] or 10).
std::pair<double, double> reward_range(const std::string& name) {
  if (name == "lift_cube") return {0.0, 6.5};
  if (name == "turn_faucet") return {-5.0, 10.0};
  return {0.0, 1.0};
}

// The manipulation tasks start every episode from the same state (maniskill-tasks.md §1: no
// qpos noise, fixed object poses); their seeds draw only backgrounds and reward point clouds.
bool deterministic_start(const std::string& name) { return name == "lift_cube" || name == "turn_faucet"; }

}  // namespace

TEST(AllTasks, RegistryHasTheIssueTasks) {
  const auto names = task_names();
  for (const char* required : {"walker_stand", "walker_walk", "walker_run", "cheetah_run", "cartpole_swingup",
                               "cartpole_balance", "reacher_easy", "finger_spin", "ball_in_cup_catch",
                               "pendulum_swingup"}) {
    EXPECT_NE(std::find(names.begin(), names.end(), required), names.end()) << required;
  }
}

TEST(AllTasks, AliasesResolve) {
  if (task_names().empty()) GTEST_SKIP();
  EXPECT_EQ(canonical_task_name("dmc_walker_walk"), "walker_walk");
  EXPECT_EQ(canonical_task_name("cup_catch"), "ball_in_cup_catch");
  EXPECT_EQ(canonical_task_name("dmc_cup_catch"), "ball_in_cup_catch");
  EXPECT_THROW(canonical_task_name("walker_fly"), std::exception);
}

TEST(AllTasks, EpisodeIsTheTimeLimitWithBoundedRewards) {
  for (const auto& name : task_names()) {
    Env e(make_task(name), physics_only(), 3);
    const int repeat = e.config().action_repeat;
    const int expected_steps = (e.traits().time_limit_steps + repeat - 1) / repeat;  // 500 for DMC
    const auto [lo, hi] = reward_range(name);
    Rng rng(11);
    const auto& first = e.reset();
    EXPECT_TRUE(first.is_first) << name;
    EXPECT_EQ(first.reward, 0.0) << name;
    EXPECT_EQ(static_cast<int>(first.obs.size()), e.obs_dim()) << name;
    int steps = 0;
    for (;;) {
      const auto& ts = e.step(random_action(rng, e.action_dim()));
      ++steps;
      ASSERT_FALSE(ts.is_first) << name;
      EXPECT_GE(ts.reward, repeat * lo) << name;
      EXPECT_LE(ts.reward, repeat * hi) << name;
      EXPECT_EQ(ts.discount, 1.0) << name;
      for (double v : ts.obs) ASSERT_TRUE(std::isfinite(v)) << name;
      if (ts.is_last) break;
      ASSERT_LT(steps, expected_steps + 1) << name;
    }
    EXPECT_EQ(steps, expected_steps) << name;
    // dm_env semantics: the step after LAST is a reset.
    EXPECT_TRUE(e.step(random_action(rng, e.action_dim())).is_first) << name;
    // Actions were clipped to the actuator range (tasks whose actions are the controls).
    if (e.action_dim() != e.physics().m->nu) continue;
    for (int i = 0; i < e.action_dim(); ++i) {
      EXPECT_LE(std::abs(e.physics().d->ctrl[i]), 1.0) << name;
    }
  }
}

TEST(AllTasks, SameSeedSameTrajectory) {
  for (const auto& name : task_names()) {
    auto run = [&](uint64_t seed) {
      Env e(make_task(name), physics_only(), seed);
      e.reset();
      Rng rng(5);
      std::vector<double> qpos;
      for (int t = 0; t < 30; ++t) {
        e.step(random_action(rng, e.action_dim()));
        qpos.insert(qpos.end(), e.physics().d->qpos, e.physics().d->qpos + e.physics().m->nq);
      }
      return qpos;
    };
    EXPECT_EQ(run(7), run(7)) << name;
    if (!deterministic_start(name)) {
      EXPECT_NE(run(7), run(8)) << name;
    }
  }
}

TEST(AllTasks, ResetWithSeedRestartsTheStream) {
  for (const auto& name : task_names()) {
    Env e(make_task(name), physics_only(), 1);
    auto first = e.reset(42).obs;
    e.reset();  // a different episode
    if (!deterministic_start(name)) {
      EXPECT_NE(e.last().obs, first) << name;
    }
    EXPECT_EQ(e.reset(42).obs, first) << name;
  }
}

TEST(EnvPool, EqualsSteppingOneByOne) {
  if (task_names().empty()) GTEST_SKIP();
  const std::string name = task_names().front();
  const int n = 3;
  EnvPool pool(n, 2, [&](int i) { return std::make_unique<Env>(make_task(name), physics_only(), 100 + i); });
  std::vector<std::unique_ptr<Env>> seq;
  for (int i = 0; i < n; ++i) seq.push_back(std::make_unique<Env>(make_task(name), physics_only(), 100 + i));
  pool.reset_all();
  for (auto& e : seq) e->reset();
  Rng rng(9);
  const int A = pool.action_dim();
  for (int t = 0; t < 40; ++t) {
    std::vector<float> actions(n * A);
    for (auto& a : actions) a = static_cast<float>(rng.uniform(-1, 1));
    pool.step(actions.data());
    for (int i = 0; i < n; ++i) {
      const auto& ts = seq[i]->step(actions.data() + i * A);
      ASSERT_EQ(pool.rewards()[i], static_cast<float>(ts.reward));
      for (int k = 0; k < pool.obs_dim(); ++k) ASSERT_EQ(pool.obs()[i * pool.obs_dim() + k], ts.obs[k]);
    }
  }
}
