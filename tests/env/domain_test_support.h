// Shared helpers of the per-domain task tests (cartpole, reacher, finger, ball_in_cup, pendulum):
// physics-only envs, hand-set states, seeded reset samples, whole episodes and camera checks.
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "common/rng.h"
#include "env/env.h"

namespace hrssm::env::domain_test {

inline EnvConfig physics_only() {
  EnvConfig c;
  c.render = false;
  return c;
}

inline std::unique_ptr<Env> make_physics_env(const std::string& task, uint64_t seed = 1) {
  return std::make_unique<Env>(make_task(task), physics_only(), seed);
}

// Writes qpos/qvel (and ctrl when given) and recomputes every derived quantity.
inline void set_state(Physics& p, const std::vector<double>& qpos, const std::vector<double>& qvel,
                      const std::vector<double>& ctrl = {}) {
  ASSERT_EQ(static_cast<int>(qpos.size()), p.m->nq);
  ASSERT_EQ(static_cast<int>(qvel.size()), p.m->nv);
  for (int i = 0; i < p.m->nq; ++i) p.d->qpos[i] = qpos[i];
  for (int i = 0; i < p.m->nv; ++i) p.d->qvel[i] = qvel[i];
  for (size_t i = 0; i < ctrl.size(); ++i) p.d->ctrl[i] = ctrl[i];
  mj_forward(p.m, p.d);
}

// qpos after each of n consecutive resets of one env (one random stream).
inline std::vector<std::vector<double>> reset_qpos_samples(Env& e, int n) {
  std::vector<std::vector<double>> out;
  for (int i = 0; i < n; ++i) {
    e.reset();
    out.emplace_back(e.physics().d->qpos, e.physics().d->qpos + e.physics().m->nq);
  }
  return out;
}

// Checks that column k of samples stays in [lo, hi] and covers it: both ends within 20% of the
// range (for 50 uniform draws a miss has probability 0.8^50 ~ 1e-5; the streams are seeded).
inline void expect_uniform_spread(const std::vector<std::vector<double>>& samples, int k, double lo, double hi,
                                  const char* what) {
  double mn = 1e300, mx = -1e300;
  for (const auto& s : samples) {
    EXPECT_GE(s[k], lo) << what;
    EXPECT_LE(s[k], hi) << what;
    mn = std::min(mn, s[k]);
    mx = std::max(mx, s[k]);
  }
  EXPECT_LT(mn, lo + 0.2 * (hi - lo)) << what;
  EXPECT_GT(mx, hi - 0.2 * (hi - lo)) << what;
}

inline double sample_std(const std::vector<double>& v) {
  double mean = 0.0;
  for (double x : v) mean += x;
  mean /= v.size();
  double var = 0.0;
  for (double x : v) var += (x - mean) * (x - mean);
  return std::sqrt(var / (v.size() - 1));
}

// A fixed, seed-free action sequence: smooth sines per action dimension.
inline std::vector<float> patterned_action(int t, int dim) {
  std::vector<float> a(dim);
  for (int i = 0; i < dim; ++i) a[i] = static_cast<float>(std::sin(0.07 * t * (i + 1) + i));
  return a;
}

// Runs one whole episode (repeat 2) and checks the dm_env contract of docs/tasks.md §1.6 / 4:
// 500 agent steps, is_last exactly on the last, reward in [0, 2], discount 1. Returns the return.
inline double check_full_episode(const std::string& task, uint64_t seed) {
  auto e = make_physics_env(task, seed);
  EXPECT_EQ(e->config().action_repeat, 2);
  const auto& first = e->reset();
  EXPECT_TRUE(first.is_first);
  double total = 0.0;
  int steps = 0;
  Rng rng(seed + 1000);
  std::vector<float> a(e->action_dim());
  for (int t = 1; t <= 500; ++t) {
    for (auto& x : a) x = static_cast<float>(rng.uniform(-1.0, 1.0));
    const auto& ts = e->step(a);
    ++steps;
    EXPECT_GE(ts.reward, 0.0);
    EXPECT_LE(ts.reward, 2.0);
    EXPECT_EQ(ts.discount, 1.0);
    EXPECT_EQ(ts.agent_step, t);
    EXPECT_EQ(ts.is_last, t == 500) << "step " << t;
    total += ts.reward;
    if (ts.is_last) break;
  }
  EXPECT_EQ(steps, 500);
  EXPECT_NEAR(e->physics().d->time, 1000 * e->task().control_timestep(), 1e-6);
  return total;
}

// qpos after every agent step of `steps` steps under patterned_action.
inline std::vector<double> qpos_trajectory(const std::string& task, uint64_t seed, int steps) {
  auto e = make_physics_env(task, seed);
  e->reset();
  std::vector<double> out;
  for (int t = 0; t < steps; ++t) {
    e->step(patterned_action(t, e->action_dim()));
    out.insert(out.end(), e->physics().d->qpos, e->physics().d->qpos + e->physics().m->nq);
  }
  return out;
}


// The spec's statistic values are MuJoCo 2.2.2's automatic ones for the upstream models, so our
// model compiled without its explicit <statistic> must give the same numbers: a check that the
// re-authored geometry (geom extents and body positions) matches.
inline void expect_automatic_statistic_matches(const std::string& task) {
  auto t = make_task(task);
  std::string xml = t->mjcf(VisualStyle::standard());
  const size_t at = xml.find("<statistic");
  ASSERT_NE(at, std::string::npos) << task;
  xml.erase(at, xml.find("/>", at) + 2 - at);
  mjModel* automatic = compile_mjcf(xml);
  mjModel* explicit_stat = compile_mjcf(t->mjcf(VisualStyle::standard()));
  EXPECT_NEAR(automatic->stat.extent, explicit_stat->stat.extent, 1e-9) << task;
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(automatic->stat.center[i], explicit_stat->stat.center[i], 1e-9) << task;
  mj_deleteModel(automatic);
  mj_deleteModel(explicit_stat);
}

// A 64x64 camera-0 env that also fills the segmentation.
inline std::unique_ptr<Env> make_render_env(const std::string& task, uint64_t seed = 1) {
  EnvConfig c;
  c.segmentation = true;
  return std::make_unique<Env>(make_task(task), c, seed);
}

// Segmentation pixels by what they show: geoms of non-world bodies (the agent), world geoms with
// the given name, other world geoms (floor, walls, rails), skybox, non-geom elements.
struct SegmentCounts {
  int agent = 0, named = 0, world = 0, sky = 0, non_geom = 0;
};
inline SegmentCounts count_segments(const Physics& p, const std::vector<int32_t>& seg,
                                    const char* named_world_geom = nullptr) {
  const int named = named_world_geom ? mj_name2id(p.m, mjOBJ_GEOM, named_world_geom) : -10;
  SegmentCounts c;
  for (int32_t id : seg) {
    if (id == -1) ++c.sky;
    else if (id < 0) ++c.non_geom;
    else if (id == named) ++c.named;
    else if (p.m->geom_bodyid[id] > 0) ++c.agent;
    else ++c.world;
  }
  return c;
}

inline bool image_is_constant(const std::vector<uint8_t>& rgb) {
  for (size_t i = 3; i < rgb.size(); ++i)
    if (rgb[i] != rgb[i % 3]) return false;
  return true;
}


// Colour keys of docs/tasks.md §5a/5b, restated here so the env tests need no distract layer.
// Blue key (natural video): B > G and B > R. Green key (DMC-GB video modes): HSV with H in
// [100, 185] degrees, S and V (0-255 scale) at least 80 and 70.
inline bool blue_keyed(const uint8_t* p) { return p[2] > p[1] && p[2] > p[0]; }
inline bool green_keyed(const uint8_t* p) {
  const double r = p[0], g = p[1], b = p[2];
  const double mx = std::max({r, g, b}), mn = std::min({r, g, b});
  if (mx == mn) return false;  // grey: no hue, S = 0
  double h = mx == r ? 60 * std::fmod((g - b) / (mx - mn), 6.0)
                     : mx == g ? 60 * ((b - r) / (mx - mn) + 2) : 60 * ((r - g) / (mx - mn) + 4);
  if (h < 0) h += 360;
  const double s = (mx - mn) / mx * 255;
  return h >= 100 && h <= 185 && s >= 80 && mx >= 70;
}

enum class KeyedMode { NaturalVideo, GreenSkyEasy, GreenSkyAndFloorHard };

// Mean keyed fraction of the 64x64 reference-quality camera-0 frame over the reset frames of
// seeds 0..n-1, in the style the mode renders with (natural video: local-suite blue floor;
// DMC-GB video_easy: uniform green sky; video_hard: green sky and floor).
inline double keyed_fraction(const std::string& task, KeyedMode mode, int n = 3) {
  EnvConfig c;
  c.reference_quality = true;
  const Rgb green{0.2, 0.8, 0.2};
  if (mode == KeyedMode::NaturalVideo) {
    c.style = VisualStyle::natural_video(make_task(task)->traits().white_floor_domain);
  } else {
    c.style.sky_rgb1 = c.style.sky_rgb2 = c.style.sky_mark = green;
    if (mode == KeyedMode::GreenSkyAndFloorHard) c.style.grid_rgb1 = c.style.grid_rgb2 = c.style.grid_mark = green;
  }
  Env e(make_task(task), c, 0);
  double total = 0.0;
  for (int seed = 0; seed < n; ++seed) {
    const auto& img = e.reset(seed).image;
    int keyed = 0;
    for (size_t i = 0; i < img.size(); i += 3)
      keyed += mode == KeyedMode::NaturalVideo ? blue_keyed(&img[i]) : green_keyed(&img[i]);
    total += keyed / (img.size() / 3.0);
  }
  return total / n;
}

// The spec's measured fractions (2.2.2, representative poses, two decimals): ours must agree
// within 0.02 (rounding plus pose-to-pose variation).
inline void expect_keyed_fractions(const std::string& task, double natural, double green_easy, double green_hard) {
  EXPECT_NEAR(keyed_fraction(task, KeyedMode::NaturalVideo), natural, 0.02) << task << " blue key";
  EXPECT_NEAR(keyed_fraction(task, KeyedMode::GreenSkyEasy), green_easy, 0.02) << task << " video_easy";
  EXPECT_NEAR(keyed_fraction(task, KeyedMode::GreenSkyAndFloorHard), green_hard, 0.02) << task << " video_hard";
}

using Vec3 = std::array<double, 3>;

// Camera `cam` (after a forward) is at `pos` with world-frame local axes x, y, z.
inline void expect_camera_pose(const Physics& p, int cam, const Vec3& pos, const Vec3& x, const Vec3& y,
                               const Vec3& z, double tol = 1e-6) {
  const double* cp = p.d->cam_xpos + 3 * cam;
  const double* r = p.d->cam_xmat + 9 * cam;  // row-major: column j is local axis j
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(cp[i], pos[i], tol) << "camera position " << i;
    EXPECT_NEAR(r[3 * i + 0], x[i], tol) << "camera x axis " << i;
    EXPECT_NEAR(r[3 * i + 1], y[i], tol) << "camera y axis " << i;
    EXPECT_NEAR(r[3 * i + 2], z[i], tol) << "camera z axis " << i;
  }
}

inline std::vector<std::string> joint_names(const mjModel* m) {
  std::vector<std::string> out;
  for (int j = 0; j < m->njnt; ++j) out.push_back(mj_id2name(m, mjOBJ_JOINT, j));
  return out;
}
inline std::vector<std::string> body_names(const mjModel* m) {
  std::vector<std::string> out;
  for (int b = 0; b < m->nbody; ++b) out.push_back(mj_id2name(m, mjOBJ_BODY, b));
  return out;
}

// Relative closeness for spec numbers given to ~5 significant digits.
inline void expect_rel(double actual, double expected, double rel, const char* what) {
  EXPECT_NEAR(actual, expected, rel * std::abs(expected)) << what;
}

// gaussian tolerance with value_at_margin 0.1 at distance d (in margins): exp(-s^2 d^2 / 2) with
// s^2 = -2 ln 0.1, i.e. 0.1^(d^2). Written independently of env/tolerance.cpp.
inline double gaussian01(double d) { return std::pow(0.1, d * d); }

}  // namespace hrssm::env::domain_test
