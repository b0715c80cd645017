#include <gtest/gtest.h>

#include <cmath>
#include <condition_variable>
#include <mutex>
#include <thread>

#include "common/error.h"
#include "render/renderer.h"
#include "render/segmentation.h"
#include "render/tiny_scene.h"

namespace hrssm::render {
namespace {

using testing::Frame;
using testing::TinyScene;

Frame render_frame(SceneRenderer& r, const TinyScene& s, bool with_seg = true) {
  Frame f(r.options().width, r.options().height);
  r.render(s.m, s.d, 0, f.rgb.data(), with_seg ? f.seg.data() : nullptr);
  return f;
}

RenderOptions options(bool reference = false, bool shadows = true, int w = 64, int h = 64) {
  RenderOptions o;
  o.width = w;
  o.height = h;
  o.reference_quality = reference;
  o.shadows = shadows;
  return o;
}

int count_red(const Frame& f, int y0, int y1) {
  int n = 0;
  for (int y = y0; y < y1; ++y)
    for (int x = 0; x < f.width; ++x) n += f.red(x, y);
  return n;
}

TEST(SceneRenderer, ImageIsNotConstant) {
  TinyScene s;
  SceneRenderer r(options());
  Frame f = render_frame(r, s, false);
  double mean = 0, var = 0;
  for (uint8_t v : f.rgb) mean += v;
  mean /= f.rgb.size();
  for (uint8_t v : f.rgb) var += (v - mean) * (v - mean);
  EXPECT_GT(std::sqrt(var / f.rgb.size()), 20.0);
}

// The box sits 0.3..0.9 m above the camera's optical axis, 4 m away with fovy 45 degrees:
// rows 64/2 * (1 - 0.9/(4 tan 22.5)) ~ 14.6 to 32 * (1 - 0.3/1.657) ~ 26.2 (row 0 = top).
TEST(SceneRenderer, RowZeroIsTheTopOfTheImage) {
  TinyScene s;
  SceneRenderer r(options());
  Frame f = render_frame(r, s, false);
  EXPECT_GT(count_red(f, 0, 32), 50);
  EXPECT_EQ(count_red(f, 0, 12), 0);
  EXPECT_EQ(count_red(f, 29, 64), 0);
  EXPECT_TRUE(f.red(32, 20));
}

TEST(SceneRenderer, SegmentationNamesTheBoxFloorAndSky) {
  TinyScene s;
  SceneRenderer r(options());
  Frame f = render_frame(r, s);
  const int box = s.geom("box"), floor = s.geom("floor");
  ASSERT_GE(box, 0);
  int red = 0, red_is_box = 0, box_pixels = 0, box_is_red = 0;
  for (int y = 0; y < f.height; ++y) {
    for (int x = 0; x < f.width; ++x) {
      red += f.red(x, y);
      red_is_box += f.red(x, y) && f.id(x, y) == box;
      box_pixels += f.id(x, y) == box;
      box_is_red += f.id(x, y) == box && f.red(x, y);
    }
  }
  EXPECT_GT(red, 50);
  EXPECT_EQ(red_is_box, red);
  EXPECT_GE(box_is_red, box_pixels * 9 / 10);  // edges may be shaded differently
  EXPECT_EQ(f.id(0, 0), kSegBackground);       // sky above the horizon
  EXPECT_EQ(f.id(63, 5), kSegBackground);
  EXPECT_EQ(f.id(32, 60), floor);              // floor below it
  for (int32_t id : f.seg) {
    EXPECT_TRUE(id == box || id == floor || id == kSegBackground) << id;
  }
}

TEST(SceneRenderer, SegmentationPassLeavesTheColourImageUnchanged) {
  TinyScene s;
  SceneRenderer r(options());
  Frame with = render_frame(r, s, true);
  Frame without = render_frame(r, s, false);
  EXPECT_EQ(with.rgb, without.rgb);
}

TEST(SceneRenderer, SameStateRendersBitIdentically) {
  TinyScene s;
  SceneRenderer r(options());
  Frame a = render_frame(r, s);
  Frame b = render_frame(r, s);
  EXPECT_EQ(a.rgb, b.rgb);
  EXPECT_EQ(a.seg, b.seg);
  SceneRenderer other(options());
  Frame c = render_frame(other, s);
  EXPECT_EQ(a.rgb, c.rgb);
}

TEST(SceneRenderer, TwoThreadsRenderConcurrentlyAndAgree) {
  TinyScene s;
  SceneRenderer main_renderer(options());
  const Frame expected = render_frame(main_renderer, s);
  constexpr int kThreads = 2, kRenders = 10;
  std::vector<int> mismatches(kThreads, -1);
  std::vector<std::thread> threads;
  for (int t = 0; t < kThreads; ++t) {
    threads.emplace_back([&, t] {
      mjData* d = mj_makeData(s.m);
      mj_forward(s.m, d);
      SceneRenderer r(options());
      Frame f(64, 64);
      int bad = 0;
      for (int i = 0; i < kRenders; ++i) {
        r.render(s.m, d, 0, f.rgb.data(), f.seg.data());
        bad += f.rgb != expected.rgb || f.seg != expected.seg;
      }
      mj_deleteData(d);
      mismatches[t] = bad;
    });
  }
  for (auto& th : threads) th.join();
  for (int t = 0; t < kThreads; ++t) EXPECT_EQ(mismatches[t], 0) << "thread " << t;
}

TEST(SceneRenderer, OneRendererMayMoveBetweenThreads) {
  TinyScene s;
  SceneRenderer r(options());
  const Frame here = render_frame(r, s);
  Frame there(64, 64);
  std::thread([&] { r.render(s.m, s.d, 0, there.rgb.data(), there.seg.data()); }).join();
  EXPECT_EQ(here.rgb, there.rgb);
  EXPECT_EQ(here.seg, there.seg);
  const Frame back = render_frame(r, s);  // the first thread's context is still usable
  EXPECT_EQ(here.rgb, back.rgb);
}

TEST(SceneRenderer, FastAndReferenceQualityLookAlike) {
  TinyScene s;
  SceneRenderer fast(options(false)), ref(options(true));
  Frame a = render_frame(fast, s), b = render_frame(ref, s);
  EXPECT_NE(a.rgb, b.rgb);  // MSAA changes edge pixels
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(a.mean(c), b.mean(c), 4.0) << "channel " << c;
  EXPECT_GT(count_red(b, 0, 32), 50);
  EXPECT_EQ(count_red(b, 32, 64), 0);
  // Segmentation through the multisampled buffer still yields only real ids.
  const int box = s.geom("box"), floor = s.geom("floor");
  int same = 0;
  for (size_t i = 0; i < b.seg.size(); ++i) {
    EXPECT_TRUE(b.seg[i] == box || b.seg[i] == floor || b.seg[i] == kSegBackground) << b.seg[i];
    same += a.seg[i] == b.seg[i];
  }
  EXPECT_GE(same, int(b.seg.size()) * 95 / 100);
}

// The light shines straight down: the box's shadow falls on the floor below it, at the floor
// point (0, 0, 0), 1 m under the optical axis: row 32 * (1 + 1/1.657) ~ 51, column 32.
TEST(SceneRenderer, ShadowsDarkenTheFloorUnderTheBox) {
  TinyScene s;
  SceneRenderer lit(options(false, true)), flat(options(false, false));
  Frame a = render_frame(lit, s, false), b = render_frame(flat, s, false);
  const uint8_t* with_shadow = a.px(32, 51);
  const uint8_t* without = b.px(32, 51);
  EXPECT_LT(int(with_shadow[0]) + 20, int(without[0]));
  EXPECT_EQ(a.px(2, 2)[2], b.px(2, 2)[2]);  // the sky is not shadowed
}

// Fast quality caps the model's 2048 shadow map at 1024; an explicit size overrides that.
TEST(SceneRenderer, ShadowMapSizeDefaultsAndOverrides) {
  TinyScene s;
  RenderOptions capped = options(), explicit_1024 = options(), coarse = options();
  explicit_1024.shadow_size = 1024;
  coarse.shadow_size = 8;  // 8x8 texels: the box shadow can no longer have its sharp edges
  SceneRenderer a(capped), b(explicit_1024), c(coarse);
  const Frame fa = render_frame(a, s, false), fb = render_frame(b, s, false);
  const Frame fc = render_frame(c, s, false);
  EXPECT_EQ(fa.rgb, fb.rgb);
  EXPECT_NE(fa.rgb, fc.rgb);
  RenderOptions negative = options();
  negative.shadow_size = -1;
  EXPECT_THROW(SceneRenderer{negative}, UsageError);
}

TEST(SceneRenderer, NonSquareImagesKeepTheirLayout) {
  TinyScene s;
  SceneRenderer r(options(false, true, 96, 48));
  Frame f = render_frame(r, s);
  EXPECT_TRUE(f.red(48, 15));                  // box above the centre row 24
  EXPECT_EQ(f.id(48, 15), s.geom("box"));
  EXPECT_EQ(f.id(48, 44), s.geom("floor"));
  EXPECT_EQ(f.id(0, 0), kSegBackground);
}

TEST(SceneRenderer, UploadTextureShowsNewSkyBytes) {
  TinyScene s;
  SceneRenderer r(options());
  const Frame before = render_frame(r, s, false);
  ASSERT_EQ(s.m->ntex, 1);
  const int n = s.m->tex_width[0] * s.m->tex_height[0];
  uint8_t* bytes = s.m->tex_rgb + s.m->tex_adr[0];
  for (int i = 0; i < n; ++i) {
    bytes[3 * i] = 0;
    bytes[3 * i + 1] = 255;
    bytes[3 * i + 2] = 0;
  }
  r.upload_texture(s.m, 0);
  Frame after = render_frame(r, s, false);
  EXPECT_NE(after.rgb, before.rgb);
  const uint8_t* sky = after.px(0, 0);
  EXPECT_GT(sky[1], 150);
  EXPECT_LT(sky[0], 60);
  EXPECT_LT(sky[2], 60);
}

// A recompiled model can land at the old address; edited texture bytes look the same to the
// renderer: without upload_texture, render() notices the changed data and rebuilds its context.
TEST(SceneRenderer, EditedTextureBytesAreNoticedWithoutUpload) {
  TinyScene s;
  SceneRenderer r(options());
  const Frame before = render_frame(r, s, false);
  uint8_t* bytes = s.m->tex_rgb + s.m->tex_adr[0];
  const int n = s.m->tex_width[0] * s.m->tex_height[0];
  for (int i = 0; i < n; ++i) bytes[3 * i + 1] = 255;  // only the green channel changes
  const Frame after = render_frame(r, s, false);
  EXPECT_GT(after.px(0, 0)[1], before.px(0, 0)[1] + 80);
  EXPECT_EQ(after.px(32, 20)[0], before.px(32, 20)[0]);  // the box is untouched
}

TEST(SceneRenderer, UploadReachesContextsOfOtherThreads) {
  TinyScene s;
  SceneRenderer r(options());
  Frame other_before(64, 64), other_after(64, 64);
  // The worker renders before and after the upload, so its context lives across it.
  std::mutex mu;
  std::condition_variable cv;
  int stage = 0;
  std::thread worker([&] {
    r.render(s.m, s.d, 0, other_before.rgb.data());
    std::unique_lock<std::mutex> lock(mu);
    stage = 1;
    cv.notify_all();
    cv.wait(lock, [&] { return stage == 2; });
    r.render(s.m, s.d, 0, other_after.rgb.data());
  });
  {
    std::unique_lock<std::mutex> lock(mu);
    cv.wait(lock, [&] { return stage == 1; });
    uint8_t* bytes = s.m->tex_rgb + s.m->tex_adr[0];
    const int n = s.m->tex_width[0] * s.m->tex_height[0];
    for (int i = 0; i < n; ++i) bytes[3 * i] = 255;  // red sky
    r.upload_texture(s.m, 0);
    stage = 2;
    cv.notify_all();
  }
  worker.join();
  const uint8_t* sky = other_after.rgb.data();  // pixel (0, 0)
  EXPECT_GT(sky[0], other_before.rgb[0] + 80);
}

TEST(SceneRenderer, NewModelPointerRebuildsTheContext) {
  TinyScene red_box, blue_box(testing::tiny_mjcf("0 0 1 1"));
  SceneRenderer r(options());
  Frame a = render_frame(r, red_box, false);
  Frame b = render_frame(r, blue_box, false);
  EXPECT_TRUE(a.red(32, 20));
  EXPECT_GT(b.px(32, 20)[2], b.px(32, 20)[0] + 60);
}

TEST(SceneRenderer, BadArgumentsAreUsageErrors) {
  TinyScene s;
  SceneRenderer r(options());
  Frame f(64, 64);
  EXPECT_THROW(r.render(s.m, s.d, 1, f.rgb.data()), UsageError);
  EXPECT_THROW(r.render(s.m, s.d, -1, f.rgb.data()), UsageError);
  EXPECT_THROW(r.upload_texture(s.m, 3), UsageError);
  EXPECT_THROW(SceneRenderer(options(false, true, 0, 64)), UsageError);
}

}  // namespace
}  // namespace hrssm::render
