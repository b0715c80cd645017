// Helpers of the walker/cheetah/hopper task tests: closed-form capsule mass properties, hand-set
// states, and the episode/determinism checks every task file runs.
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "common/rng.h"
#include "env/env.h"

namespace hrssm::env::testing {

// Exact (MuJoCo >= 2.1.5) capsule of radius r and half-length h at density 1000.
inline double capsule_volume(double r, double h) { return M_PI * r * r * 2.0 * h + 4.0 / 3.0 * M_PI * r * r * r; }
inline double capsule_mass(double r, double h) { return 1000.0 * capsule_volume(r, h); }

// Principal moments about the capsule's centre, ascending: axial, then twice the transverse one.
// Transverse: cylinder m_c (r^2/4 + (2h)^2/12) plus both hemispheres m_s (2r^2/5 + h^2 + 3hr/4).
inline std::array<double, 3> capsule_inertia(double r, double h, double scale = 1.0) {
  const double mc = 1000.0 * M_PI * r * r * 2.0 * h;
  const double ms = 1000.0 * 4.0 / 3.0 * M_PI * r * r * r;
  const double axial = mc * r * r / 2.0 + ms * 2.0 * r * r / 5.0;
  const double transverse = mc * (r * r / 4.0 + h * h / 3.0) + ms * (2.0 * r * r / 5.0 + h * h + 0.75 * h * r);
  return {scale * axial, scale * transverse, scale * transverse};
}

inline std::array<double, 3> sorted_body_inertia(const mjModel* m, int body) {
  std::array<double, 3> I{m->body_inertia[3 * body], m->body_inertia[3 * body + 1], m->body_inertia[3 * body + 2]};
  std::sort(I.begin(), I.end());
  return I;
}

inline EnvConfig physics_only() {
  EnvConfig c;
  c.render = false;
  return c;
}

inline std::unique_ptr<Env> make_env(const std::string& task, uint64_t seed = 0) {
  return std::make_unique<Env>(make_task(task), physics_only(), seed);
}

// One env per task name for the hand-set-state tests: compiling a model (its 800x4800 skybox)
// takes ~0.2 s, so those tests share it. set_state resets the data each time.
inline Env& shared_env(const std::string& task) {
  static std::map<std::string, std::unique_ptr<Env>> envs;
  auto& e = envs[task];
  if (!e) e = make_env(task);
  return *e;
}

// Writes qpos/qvel (missing entries are 0) and recomputes everything the reward reads.
inline void set_state(Physics& p, const std::vector<double>& qpos, const std::vector<double>& qvel = {}) {
  mj_resetData(p.m, p.d);
  std::copy(qpos.begin(), qpos.end(), p.d->qpos);
  std::copy(qvel.begin(), qvel.end(), p.d->qvel);
  mj_forward(p.m, p.d);
}

inline std::vector<std::string> joint_names(const mjModel* m) {
  std::vector<std::string> names;
  for (int j = 0; j < m->njnt; ++j) names.emplace_back(mj_id2name(m, mjOBJ_JOINT, j));
  return names;
}

inline std::vector<float> fixed_actions(int n, int t) {
  std::vector<float> a(n);
  for (int i = 0; i < n; ++i) a[i] = static_cast<float>(std::sin(0.37 * t + 1.3 * i));
  return a;
}

// qpos after each of `steps` agent steps under a fixed action sequence.
inline std::vector<double> qpos_trajectory(const std::string& task, uint64_t seed, int steps) {
  auto env = make_env(task);
  env->reset(seed);
  std::vector<double> traj;
  const Physics& p = env->physics();
  for (int t = 0; t < steps; ++t) {
    env->step(fixed_actions(env->action_dim(), t));
    traj.insert(traj.end(), p.d->qpos, p.d->qpos + p.m->nq);
  }
  return traj;
}

// 1000 control steps = 500 agent steps at repeat 2, LAST exactly on step 500, rewards in [0, 2].
inline void expect_500_step_episode(const std::string& task) {
  auto env = make_env(task, 4);
  EXPECT_TRUE(env->reset().is_first);
  Rng rng(2);
  for (int t = 1; t <= 500; ++t) {
    std::vector<float> a(env->action_dim());
    for (auto& x : a) x = static_cast<float>(rng.uniform(-1.0, 1.0));
    const TimeStep& ts = env->step(a);
    ASSERT_GE(ts.reward, 0.0) << task << " step " << t;
    ASSERT_LE(ts.reward, 2.0) << task << " step " << t;
    ASSERT_EQ(ts.is_last, t == 500) << task << " step " << t;
    ASSERT_EQ(ts.discount, 1.0);
  }
  EXPECT_NEAR(env->physics().d->time, 1000 * env->task().control_timestep(), 1e-6) << task;
}

// Renders camera 0 after a reset: the image is not constant and the agent is in view
// (segmentation has pixels of body geoms, i.e. geoms other than the floor, geom 0), and the floor
// and sky show too. Rendering is slow-ish on CPU, so this runs once per domain.
inline void expect_agent_in_view(const std::string& task) {
  EnvConfig cfg;
  cfg.segmentation = true;
  Env env(make_task(task), cfg, 1);
  const TimeStep& ts = env.reset(1);
  ASSERT_EQ(ts.image.size(), 64u * 64u * 3u);
  ASSERT_EQ(ts.segmentation.size(), 64u * 64u);
  EXPECT_NE(*std::min_element(ts.image.begin(), ts.image.end()), *std::max_element(ts.image.begin(), ts.image.end()));
  int agent = 0, floor = 0, sky = 0;
  for (int32_t id : ts.segmentation) {
    if (id > 0) ++agent;
    if (id == 0) ++floor;
    if (id == -1) ++sky;
  }
  EXPECT_GT(agent, 40) << task;  // >1% of the frame
  EXPECT_GT(floor, 200) << task;
  EXPECT_GT(sky, 40) << task;  // the skybox above the horizon
  EXPECT_LT(agent, 64 * 64 / 2) << task;
}

}  // namespace hrssm::env::testing
