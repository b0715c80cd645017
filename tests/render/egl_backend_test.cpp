#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <thread>

#include "render/renderer.h"
#include "render/segmentation.h"
#include "render/tiny_scene.h"

namespace hrssm::render {
namespace {

// The child process of the test below: renders the tiny scene through EGL on two threads and
// exits 0 when the image is right (or when this machine has no usable EGL at all), 1 otherwise.
[[noreturn]] void render_with_egl_and_exit() {
  set_default_backend(GlBackend::EGL);
  testing::TinyScene s;
  testing::Frame a(64, 64), b(64, 64);
  try {
    SceneRenderer r{RenderOptions{}};
    r.render(s.m, s.d, 0, a.rgb.data(), a.seg.data());
  } catch (const std::runtime_error& e) {
    std::fprintf(stderr, "no usable EGL here (%s): nothing to check\n", e.what());
    std::exit(0);
  }
  std::thread([&] {
    SceneRenderer r{RenderOptions{}};
    r.render(s.m, s.d, 0, b.rgb.data(), b.seg.data());
  }).join();
  const bool ok = resolved_backend() == GlBackend::EGL && a.red(32, 20) &&
                  a.id(32, 20) == s.geom("box") && a.id(0, 0) == kSegBackground &&
                  a.rgb == b.rgb && a.seg == b.seg;
  std::exit(ok ? 0 : 1);
}

// The backend is fixed per process (MuJoCo loads GL once), so EGL runs in a fresh process:
// the "threadsafe" death-test style re-executes this test binary for the statement.
TEST(EglBackend, RendersTheTinySceneInAFreshProcess) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  EXPECT_EXIT(render_with_egl_and_exit(), ::testing::ExitedWithCode(0), "");
}

}  // namespace
}  // namespace hrssm::render
