#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <string>

#include "common/error.h"

#include "distract/dcs_background.h"
#include "distract/dcs_camera.h"
#include "distract/dcs_color.h"
#include "distract/hook_chain.h"
#include "env_fixtures.h"

namespace hrssm::distract {
namespace {

using testing::actions;
using testing::distracted_env;
using testing::render_config;

TEST(DcsCamera, ScalesAtDifficulty) {
  const CameraScales k = CameraScales::at(0.1);
  EXPECT_NEAR(k.vertical_delta, 0.15708, 1e-5);
  EXPECT_NEAR(k.vel_std, 0.01, 1e-12);
  EXPECT_NEAR(k.max_vel, 0.04, 1e-12);
  EXPECT_NEAR(k.roll_std, 0.0010472, 1e-7);
  EXPECT_NEAR(k.max_roll_vel, 0.0062832, 1e-7);
  EXPECT_NEAR(k.max_zoom_in, 0.05, 1e-12);
  EXPECT_NEAR(k.max_zoom_out, 0.15, 1e-12);
}

TEST(DcsCamera, SphericalRoundTrip) {
  const Vec3 p{0.3, -2.0, 1.2};
  const Vec3 s = to_spherical(p);
  const Vec3 q = to_cartesian(s);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(q[i], p[i], 1e-12);
  const Vec3 w = to_spherical({-0.00881, -2, 1.22766});  // walker, Appendix B
  EXPECT_NEAR(w[0], 2.3467, 1e-4);
  EXPECT_NEAR(w[1], -1.5752, 1e-4);
  EXPECT_NEAR(w[2], 1.0203, 1e-4);
}

// -(third column) of a camera matrix is its optical axis.
Vec3 optical_axis(const Mat3& m) { return {-m[2], -m[5], -m[8]}; }

TEST(DcsCamera, LookAtPointsTheOpticalAxisAtTheTarget) {
  Rng rng(3);
  for (int t = 0; t < 20; ++t) {
    const Vec3 pos{rng.uniform(-3, 3), rng.uniform(-3, 3), rng.uniform(0.5, 3)};
    const Vec3 target{rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(0, 1)};
    Vec3 d{target[0] - pos[0], target[1] - pos[1], target[2] - pos[2]};
    const double n = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    for (double& x : d) x /= n;
    const Mat3 r = mat_mul(lookat_no_roll(target, pos), rot_z(0.1));  // roll keeps the axis
    const Vec3 a = optical_axis(r);
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(a[i], d[i], 1e-9);
    // Orthonormal with det +1.
    const Mat3 rt{r[0], r[3], r[6], r[1], r[4], r[7], r[2], r[5], r[8]};
    const Mat3 id = mat_mul(r, rt);
    for (int i = 0; i < 9; ++i) EXPECT_NEAR(id[i], i % 4 == 0 ? 1.0 : 0.0, 1e-9);
    const Mat3 ra = lookat_axis_angle(target, pos);
    const Vec3 b = optical_axis(ra);
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(b[i], d[i], 2e-3);  // the 1e-4 regulariser
  }
}

struct CameraCase {
  const char* task;
  double r0, h0, v0;
  double r_lo, r_hi, h_lo, h_hi, v_lo, v_hi;  // Appendix B at s = 0.1
};

class DcsCameraLimits : public ::testing::TestWithParam<CameraCase> {};

TEST_P(DcsCameraLimits, StartAndLimitsMatchAppendixBAndTheWalkStaysInside) {
  const CameraCase c = GetParam();
  DistractionSpec spec;
  spec.mode = "camera";
  auto env = distracted_env(c.task, spec, 17, render_config(false));
  auto* cam = dynamic_cast<DcsCameraHook*>(env->hook());
  ASSERT_NE(cam, nullptr);
  env->reset();
  const double tol = 2e-4;
  EXPECT_NEAR(cam->start_rhv()[0], c.r0, tol);
  EXPECT_NEAR(cam->start_rhv()[1], c.h0, tol);
  EXPECT_NEAR(cam->start_rhv()[2], c.v0, tol);
  EXPECT_NEAR(cam->lo()[0], c.r_lo, tol);
  EXPECT_NEAR(cam->hi()[0], c.r_hi, tol);
  EXPECT_NEAR(cam->lo()[1], c.h_lo, tol);
  EXPECT_NEAR(cam->hi()[1], c.h_hi, tol);
  EXPECT_NEAR(cam->lo()[2], c.v_lo, tol);
  EXPECT_NEAR(cam->hi()[2], c.v_hi, tol);
  const Vec3 first = cam->position();
  double moved = 0;
  for (const auto& a : actions(env->action_dim(), 60, 2)) {
    env->step(a);
    const Vec3 s = cam->rhv();
    for (int i = 0; i < 3; ++i) {
      EXPECT_GE(s[i], cam->lo()[i] - 1e-12);
      EXPECT_LE(s[i], cam->hi()[i] + 1e-12);
    }
    EXPECT_LE(std::abs(cam->roll()), M_PI / 2 * 0.1 + 1e-12);
    // The render used the distracted pose.
    const mjData* d = env->physics().d;
    for (int i = 0; i < 3; ++i) EXPECT_DOUBLE_EQ(d->cam_xpos[i], cam->position()[i]);
    for (int i = 0; i < 9; ++i) EXPECT_DOUBLE_EQ(d->cam_xmat[i], cam->xmat()[i]);
    moved = std::max(moved, std::hypot(cam->position()[0] - first[0], cam->position()[1] - first[1],
                                       cam->position()[2] - first[2]));
  }
  EXPECT_GT(moved, 1e-3);  // the camera really moves
}

INSTANTIATE_TEST_SUITE_P(
    AppendixB, DcsCameraLimits,
    ::testing::Values(CameraCase{"cartpole_swingup", 4.1231, -1.5708, 1.3258, 3.9170, 4.7416, -1.7279, -1.4137,
                                 1.1687, 1.4829},
                      CameraCase{"walker_walk", 2.3467, -1.5752, 1.0203, 2.2294, 2.6988, -1.7323, -1.4181, 0.8632,
                                 1.1774},
                      CameraCase{"cheetah_run", 3.0039, -1.5834, 1.5212, 2.8537, 3.4545, -1.7405, -1.4263, 1.3641,
                                 1.5708},
                      CameraCase{"reacher_easy", 0.75, 0, 0, 0.7125, 0.8625, -0.1571, 0.1571, -0.1571, 0.1571}));

TEST(DcsCamera, ImageDiffersFromTheCleanCameraAndIsReproducible) {
  DistractionSpec spec;
  spec.mode = "camera";
  auto a = distracted_env("finger_spin", spec, 4, render_config(false));
  auto b = distracted_env("finger_spin", spec, 4, render_config(false));
  env::Env clean(env::make_task("finger_spin"), render_config(false), 4);
  EXPECT_NE(a->reset().image, clean.reset().image);
  EXPECT_EQ(a->last().image, b->reset().image);
  for (const auto& act : actions(a->action_dim(), 3, 8)) EXPECT_EQ(a->step(act).image, b->step(act).image);
}

TEST(DistractingCs, BackgroundColourAndCameraTogether) {
  DistractionSpec spec;
  spec.mode = "distracting_cs";
  spec.sky_size = 64;
  auto env = distracted_env("cartpole_swingup", spec, 6, render_config(false));
  auto* chain = dynamic_cast<HookChain*>(env->hook());
  ASSERT_NE(chain, nullptr);
  ASSERT_EQ(chain->size(), 3u);
  auto* bg = dynamic_cast<DcsBackgroundHook*>(chain->at(0));
  auto* cam = dynamic_cast<DcsCameraHook*>(chain->at(1));
  auto* col = dynamic_cast<DcsColorHook*>(chain->at(2));
  ASSERT_TRUE(bg && cam && col);
  env->reset();
  const mjModel* m = env->physics().m;
  const int grid = mj_name2id(m, mjOBJ_MATERIAL, "grid");
  EXPECT_FLOAT_EQ(m->mat_rgba[4 * grid + 3], 0.3f);  // cartpole floor alpha
  EXPECT_EQ(m->tex_width[0], 64);
  EXPECT_EQ(m->tex_height[0], 64);  // one square image on all six faces
  EXPECT_LT(bg->clip_index(), 4);   // first 4 clips at difficulty 0.1
  // Alpha of every material except grid untouched; rgb within the colour limits.
  std::vector<float> alpha(m->nmat);
  for (int i = 0; i < m->nmat; ++i) alpha[i] = m->mat_rgba[4 * i + 3];
  auto prev_image = env->last().image;
  int prev_index = bg->frame_index();
  for (const auto& a : actions(env->action_dim(), 20, 3)) {
    const auto& ts = env->step(a);
    // One move per agent step (two control steps), bouncing at the ends.
    EXPECT_EQ(std::abs(bg->frame_index() - prev_index) <= 1, true);
    prev_index = bg->frame_index();
    for (int i = 0; i < m->nmat; ++i) {
      EXPECT_EQ(m->mat_rgba[4 * i + 3], alpha[i]);
      for (int c = 0; c < 3; ++c) {
        EXPECT_GE(m->mat_rgba[4 * i + c], col->lo()[3 * i + c] - 1e-6);
        EXPECT_LE(m->mat_rgba[4 * i + c], col->hi()[3 * i + c] + 1e-6);
      }
    }
    EXPECT_NE(ts.image, prev_image);
    prev_image = ts.image;
  }
  // The colour limits are +-0.1 around the compiled values: "self" is (0.7, 0.5, 0.3).
  const int self = mj_name2id(m, mjOBJ_MATERIAL, "self");
  EXPECT_NEAR(col->lo()[3 * self], 0.6, 1e-6);
  EXPECT_NEAR(col->hi()[3 * self + 2], 0.4, 1e-6);
}

TEST(DistractingCs, SameSeedSameImages) {
  DistractionSpec spec;
  spec.mode = "distracting_cs";
  spec.sky_size = 64;
  auto a = distracted_env("walker_walk", spec, 12, render_config(false));
  auto b = distracted_env("walker_walk", spec, 12, render_config(false));
  EXPECT_EQ(a->reset().image, b->reset().image);
  for (const auto& act : actions(a->action_dim(), 4, 9)) EXPECT_EQ(a->step(act).image, b->step(act).image);
}

}  // namespace
}  // namespace hrssm::distract

namespace hrssm::distract {
namespace {

// The floor alpha each DCS task gets at reset (walker/cheetah 1, reacher 0, the others 0.3).
TEST(DistractingCs, FloorAlphaAtResetPerTask) {
  const std::map<std::string, float> alpha{{"walker_walk", 1.0f},  {"cheetah_run", 1.0f},
                                           {"reacher_easy", 0.0f}, {"cartpole_swingup", 0.3f},
                                           {"finger_spin", 0.3f},  {"ball_in_cup_catch", 0.3f}};
  DistractionSpec spec;
  spec.mode = "distracting_cs";
  spec.sky_size = 16;
  for (const auto& [task, want] : alpha) {
    auto env = distracted_env(task, spec, 4, render_config(false));
    env->reset();
    const mjModel* m = env->physics().m;
    EXPECT_FLOAT_EQ(m->mat_rgba[4 * mj_name2id(m, mjOBJ_MATERIAL, "grid") + 3], want) << task;
  }
}

// The camera walk stays in the upper quadrant (v in [0, pi/2], h in [-pi, 0]) except on reacher.
TEST(DistractingCs, CameraUpperQuadrantExceptReacher) {
  DistractionSpec spec;
  spec.mode = "camera";
  spec.difficulty = 1.0;
  for (const char* task : {"walker_walk", "cheetah_run", "cartpole_swingup", "finger_spin", "ball_in_cup_catch",
                           "reacher_easy"}) {
    auto env = distracted_env(task, spec, 4, render_config(false));
    env->reset();
    const auto* cam = dynamic_cast<DcsCameraHook*>(env->hook());
    ASSERT_NE(cam, nullptr) << task;
    const bool inside = cam->lo()[2] >= 0 && cam->hi()[2] <= M_PI / 2 && cam->lo()[1] >= -M_PI && cam->hi()[1] <= 0;
    EXPECT_EQ(inside, std::string(task) != "reacher_easy") << task;
  }
}

TEST(DistractingCs, BackgroundIndexBouncesAtTheClipEnds) {
  // A 3-frame clip: walk the index by hand through the control-step rule.
  struct Three : ClipSource {
    int size() const override { return 1; }
    std::string name(int) const override { return "three"; }
    std::string key() const override { return "three-frames"; }
    ClipPtr load(int, const FrameFormat& f) const override {
      auto c = std::make_shared<Clip>();
      c->width = c->height = f.width;
      c->frames.assign(3, std::vector<uint8_t>(static_cast<size_t>(f.width) * f.width * 3));
      return c;
    }
  };
  auto cache = std::make_shared<ClipCache>(std::make_shared<Three>(), FrameFormat{8, 8, false, 0}, 1 << 20);
  DcsBackgroundHook hook(cache, 1, 1.0, 5);
  env::EnvConfig cfg;
  cfg.render = false;
  env::Env e(env::make_task("cartpole_balance"), cfg, 1);
  hook.on_reset(e.physics());
  std::vector<int> seen{hook.frame_index()};
  for (int count = 1; count <= 16; ++count) {
    hook.on_control_step(e.physics(), count);
    if (count % 2 == 0) seen.push_back(hook.frame_index());
  }
  for (size_t i = 1; i < seen.size(); ++i) {
    EXPECT_GE(seen[i], 0);
    EXPECT_LE(seen[i], 2);
    EXPECT_LE(std::abs(seen[i] - seen[i - 1]), 1);
  }
  // Both ends are reached within 8 moves on 3 frames (ping-pong).
  EXPECT_NE(std::find(seen.begin(), seen.end(), 0), seen.end());
  EXPECT_NE(std::find(seen.begin(), seen.end(), 2), seen.end());
}

}  // namespace
}  // namespace hrssm::distract
