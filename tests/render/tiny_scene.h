// A tiny MJCF for render tests: a red box floating in the upper half of a fixed camera's view,
// a grey floor in the lower half, a gradient skybox behind, one light from above.
#pragma once

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <mujoco/mujoco.h>
#include <unistd.h>

namespace hrssm::render::testing {

// box_rgba: colour of the box geom, as the MJCF attribute string.
inline std::string tiny_mjcf(const std::string& box_rgba = "1 0 0 1") {
  return R"(<mujoco model="tiny">
  <asset>
    <texture name="sky" type="skybox" builtin="gradient" rgb1="0.4 0.6 0.8" rgb2="0 0 0"
             width="32" height="32"/>
  </asset>
  <worldbody>
    <light pos="0 0 4" dir="0 0 -1"/>
    <geom name="floor" type="plane" size="10 10 0.1" rgba="0.5 0.5 0.5 1"/>
    <body name="box" pos="0 0 1.6">
      <geom name="box" type="box" size="0.3 0.3 0.3" rgba=")" + box_rgba + R"("/>
    </body>
    <camera name="front" pos="0 -4 1" xyaxes="1 0 0 0 0 1"/>
  </worldbody>
</mujoco>)";
}

// Owns a compiled model and its data, after mj_forward.
class TinyScene {
 public:
  explicit TinyScene(const std::string& xml = tiny_mjcf()) {
    namespace fs = std::filesystem;
    const fs::path path = fs::temp_directory_path() /
        ("hrssm_render_test_" + std::to_string(getpid()) + "_" +
         std::to_string(reinterpret_cast<uintptr_t>(this)) + ".xml");
    { std::ofstream(path) << xml; }
    char err[512] = "";
    m = mj_loadXML(path.string().c_str(), nullptr, err, sizeof(err));
    fs::remove(path);
    if (!m) throw std::runtime_error(std::string("tiny scene: ") + err);
    d = mj_makeData(m);
    mj_forward(m, d);
  }
  ~TinyScene() {
    mj_deleteData(d);
    mj_deleteModel(m);
  }
  TinyScene(const TinyScene&) = delete;
  TinyScene& operator=(const TinyScene&) = delete;

  int geom(const char* name) const { return mj_name2id(m, mjOBJ_GEOM, name); }

  mjModel* m = nullptr;
  mjData* d = nullptr;
};

// A rendered frame: rgb bytes (row 0 top) and segmentation ids.
struct Frame {
  int width = 0, height = 0;
  std::vector<uint8_t> rgb;
  std::vector<int32_t> seg;

  Frame(int w, int h) : width(w), height(h), rgb(size_t(w) * h * 3), seg(size_t(w) * h) {}
  const uint8_t* px(int x, int y) const { return &rgb[(size_t(y) * width + x) * 3]; }
  int32_t id(int x, int y) const { return seg[size_t(y) * width + x]; }
  // Clearly red: the box colour under any of the scene's lighting.
  bool red(int x, int y) const {
    const uint8_t* p = px(x, y);
    return p[0] > 100 && p[0] > p[1] + 60 && p[0] > p[2] + 60;
  }
  double mean(int channel) const {
    double s = 0;
    for (size_t i = channel; i < rgb.size(); i += 3) s += rgb[i];
    return s / (double(width) * height);
  }
};

}  // namespace hrssm::render::testing
