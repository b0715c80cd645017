// Offscreen render throughput on a tiny model: renders per second at 64x64 for fast vs reference
// quality, shadows on/off, optional segmentation pass, on 1 and 2 threads (each thread has its
// own renderer and mjData, as environments in a pool do). Also prints process CPU time per render
// and the mean/max byte difference of each case's image from reference quality and from fast.
// On OSMesa, LP_NUM_THREADS (llvmpipe's worker threads; 0 = render on the calling thread) matters.
//
//   bench_render [--seconds S] [--size N] [--gl auto|osmesa|egl]
#include <mujoco/mujoco.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "render/renderer.h"

namespace {

using hrssm::render::RenderOptions;
using hrssm::render::SceneRenderer;
using Clock = std::chrono::steady_clock;

// A box above a floor with a gradient skybox (800x800 faces, like the DMC skybox) and one light.
const char* kModel = R"(<mujoco model="bench">
  <asset>
    <texture name="sky" type="skybox" builtin="gradient" rgb1="0.4 0.6 0.8" rgb2="0 0 0"
             width="800" height="800" mark="random" markrgb="1 1 1"/>
    <texture name="grid" type="2d" builtin="checker" rgb1=".1 .2 .3" rgb2=".2 .3 .4" width="300"
             height="300" mark="edge" markrgb=".2 .3 .4"/>
    <material name="grid" texture="grid" texrepeat="1 1" texuniform="true" reflectance=".2"/>
  </asset>
  <worldbody>
    <light pos="0 0 4" dir="0 0 -1"/>
    <geom name="floor" type="plane" size="10 10 0.1" material="grid"/>
    <body name="box" pos="0 0 1.6">
      <geom type="box" size="0.3 0.3 0.3" rgba="0.7 0.5 0.3 1"/>
      <geom type="capsule" fromto="0 0 -0.3 0 0 -1.2" size="0.05" rgba="0.7 0.4 0.2 1"/>
    </body>
    <camera name="front" pos="0 -4 1" xyaxes="1 0 0 0 0 1"/>
  </worldbody>
</mujoco>)";

mjModel* load_model() {
  const auto path = std::filesystem::temp_directory_path() /
                    ("hrssm_bench_render_" + std::to_string(getpid()) + ".xml");
  { std::ofstream(path) << kModel; }
  char err[512] = "";
  mjModel* m = mj_loadXML(path.string().c_str(), nullptr, err, sizeof(err));
  std::filesystem::remove(path);
  if (!m) throw std::runtime_error(std::string("bench model: ") + err);
  return m;
}

struct Case {
  const char* name;
  bool reference, shadows, segmentation;
  int shadow_size;  // 0: automatic (reference 2048, fast 1024)
};

// One frame of the current state.
std::vector<uint8_t> frame(const mjModel* m, const RenderOptions& opt) {
  mjData* d = mj_makeData(m);
  mj_forward(m, d);
  SceneRenderer r(opt);
  std::vector<uint8_t> rgb(size_t(opt.width) * opt.height * 3);
  r.render(m, d, 0, rgb.data());
  mj_deleteData(d);
  return rgb;
}

// Mean and max absolute byte difference of a and b.
void compare(const std::vector<uint8_t>& a, const std::vector<uint8_t>& b, double& mean, int& max) {
  mean = 0;
  max = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    const int d = std::abs(int(a[i]) - int(b[i]));
    mean += d;
    if (d > max) max = d;
  }
  mean /= a.size();
}

double process_cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

struct Rate {
  double per_second;   // renders per wall-clock second, all threads together
  double cpu_ms_each;  // process CPU time per render (llvmpipe's own worker threads included):
                       // robust to other load on a shared machine
};

// Renders on `threads` threads for `seconds`.
Rate measure(const mjModel* m, const RenderOptions& opt, bool seg, int threads, double seconds) {
  std::atomic<bool> go{false}, stop{false};
  std::vector<long> counts(threads, 0);
  std::vector<std::thread> pool;
  std::atomic<int> ready{0};
  for (int t = 0; t < threads; ++t) {
    pool.emplace_back([&, t] {
      mjData* d = mj_makeData(m);
      mj_forward(m, d);
      SceneRenderer r(opt);
      std::vector<uint8_t> rgb(size_t(opt.width) * opt.height * 3);
      std::vector<int32_t> ids(size_t(opt.width) * opt.height);
      r.render(m, d, 0, rgb.data(), seg ? ids.data() : nullptr);  // context + upload: not timed
      ++ready;
      while (!go) std::this_thread::yield();
      long n = 0;
      while (!stop) {
        r.render(m, d, 0, rgb.data(), seg ? ids.data() : nullptr);
        ++n;
      }
      counts[t] = n;
      mj_deleteData(d);
    });
  }
  while (ready < threads) std::this_thread::yield();
  const auto t0 = Clock::now();
  const double cpu0 = process_cpu_seconds();
  go = true;
  std::this_thread::sleep_for(std::chrono::duration<double>(seconds));
  stop = true;
  for (auto& th : pool) th.join();
  const double cpu = process_cpu_seconds() - cpu0;
  const double elapsed = std::chrono::duration<double>(Clock::now() - t0).count();
  long total = 0;
  for (long c : counts) total += c;
  return {total / elapsed, total ? 1e3 * cpu / total : 0.0};
}

}  // namespace

int main(int argc, char** argv) {
  double seconds = 2.0;
  int size = 64;
  for (int i = 1; i + 1 < argc; i += 2) {
    if (!std::strcmp(argv[i], "--seconds")) seconds = std::atof(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--size")) size = std::atoi(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--gl"))
      hrssm::render::set_default_backend(hrssm::render::parse_backend(argv[i + 1]));
    else {
      std::fprintf(stderr, "usage: %s [--seconds S] [--size N] [--gl auto|osmesa|egl]\n", argv[0]);
      return 2;
    }
  }
  mjModel* m = load_model();
  std::printf("backend %s, %dx%d, %.1f s per case, hardware threads %u\n",
              hrssm::render::backend_name(hrssm::render::resolved_backend()), size, size, seconds,
              std::thread::hardware_concurrency());
  const Case cases[] = {
      {"reference (640x480 4xMSAA), shadows", true, true, false, 0},
      {"reference, no shadows", true, false, false, 0},
      {"fast, shadows (map 1024)", false, true, false, 0},
      {"fast, no shadows", false, false, false, 0},
      {"fast, shadows map 2048", false, true, false, 2048},
      {"fast, shadows map 512", false, true, false, 512},
      {"fast, shadows, + segmentation", false, true, true, 0},
  };
  RenderOptions ref_opt;
  ref_opt.width = ref_opt.height = size;
  ref_opt.reference_quality = true;
  const std::vector<uint8_t> reference = frame(m, ref_opt);
  RenderOptions fast_opt = ref_opt;
  fast_opt.reference_quality = false;
  const std::vector<uint8_t> fast = frame(m, fast_opt);
  std::printf("%-38s %9s %9s %9s %9s %16s %16s\n", "case", "1 thr/s", "cpu ms", "2 thr/s",
              "cpu ms", "vs ref mean/max", "vs fast mean/max");
  for (const Case& c : cases) {
    RenderOptions opt;
    opt.width = opt.height = size;
    opt.reference_quality = c.reference;
    opt.shadows = c.shadows;
    opt.shadow_size = c.shadow_size;
    double ref_mean = 0, fast_mean = 0;
    int ref_max = 0, fast_max = 0;
    const std::vector<uint8_t> img = frame(m, opt);
    compare(img, reference, ref_mean, ref_max);
    compare(img, fast, fast_mean, fast_max);
    const Rate one = measure(m, opt, c.segmentation, 1, seconds);
    const Rate two = measure(m, opt, c.segmentation, 2, seconds);
    std::printf("%-38s %9.1f %9.2f %9.1f %9.2f %10.2f %5d %10.2f %5d\n", c.name, one.per_second,
                one.cpu_ms_each, two.per_second, two.cpu_ms_each, ref_mean, ref_max, fast_mean,
                fast_max);
    std::fflush(stdout);
  }
  mj_deleteModel(m);
  return 0;
}
