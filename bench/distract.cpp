// Per-frame overhead of each distraction mode over `none` (walker_walk, 64x64, action repeat 2).
//
// For every mode: one env, a few warm-up steps, then timed agent steps (render included) and
// timed resets (DMC-GB modes recompile the model at every reset). Overhead = mode - none.
// Usage: bench_distract [steps=300] [resets=3] [task=walker_walk]
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <string>
#include <vector>

#include "common/rng.h"
#include "distract/spec.h"
#include "env/env.h"

using namespace hrssm;
using Clock = std::chrono::steady_clock;

namespace {

struct Case {
  std::string label;
  distract::DistractionSpec spec;
};

std::vector<Case> cases() {
  std::vector<Case> out;
  auto add = [&](std::string label, std::string mode, auto edit) {
    distract::DistractionSpec s;
    s.mode = mode;
    edit(s);
    out.push_back({std::move(label), s});
  };
  auto none = [](distract::DistractionSpec&) {};
  add("none", "none", none);
  add("video (segmentation, stream)", "video", none);
  add("video (key=blue)", "video", [](auto& s) { s.key = "blue"; });
  add("video (episode playback)", "video", [](auto& s) { s.playback = "episode"; });
  add("color_easy", "color_easy", none);
  add("color_hard", "color_hard", none);
  add("video_easy", "video_easy", none);
  add("video_hard", "video_hard", none);
  add("camera", "camera", none);
  add("distracting_cs (sky 256)", "distracting_cs", none);
  add("distracting_cs (sky 800)", "distracting_cs", [](auto& s) { s.sky_size = 800; });
  add("images", "images", none);
  add("none (again: noise check)", "none", none);
  return out;
}

double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

// Process CPU time (all threads: the GL rasteriser's and the decode thread's included). On a
// shared machine it is steadier than wall time.
double cpu_ms() { return 1000.0 * std::clock() / CLOCKS_PER_SEC; }

}  // namespace

int main(int argc, char** argv) {
  const int steps = argc > 1 ? std::atoi(argv[1]) : 300;
  const int resets = argc > 2 ? std::atoi(argv[2]) : 3;
  const std::string task = argc > 3 ? argv[3] : "walker_walk";
  env::EnvConfig cfg;
  cfg.width = cfg.height = 64;
  std::printf("task %s, 64x64, %d agent steps, %d resets per mode\n", task.c_str(), steps, resets);
  std::printf("%-30s %9s %10s %9s %10s %10s %10s\n", "mode", "step ms", "overhead", "step cpu", "overhead",
              "reset ms", "setup ms");
  double base_step = 0, base_cpu = 0, base_reset = 0;
  for (const Case& c : cases()) {
    auto t_setup = Clock::now();
    env::Env e(env::make_task(task), cfg, 1);
    e.set_hook(distract::make_distraction(c.spec, e.task(), 1));
    e.reset();
    const double setup = ms_since(t_setup);
    Rng rng(2);
    std::vector<float> a(e.action_dim());
    auto random_step = [&] {
      for (float& x : a) x = static_cast<float>(rng.uniform(-1, 1));
      e.step(a);
    };
    for (int i = 0; i < 10; ++i) random_step();
    auto t0 = Clock::now();
    const double c0 = cpu_ms();
    for (int i = 0; i < steps; ++i) random_step();
    const double step_ms = ms_since(t0) / steps;
    const double step_cpu = (cpu_ms() - c0) / steps;
    t0 = Clock::now();
    for (int i = 0; i < resets; ++i) e.reset();
    const double reset_ms = ms_since(t0) / resets;
    if (c.label == "none") {  // the first row is the baseline
      base_step = step_ms;
      base_cpu = step_cpu;
      base_reset = reset_ms;
    }
    std::printf("%-30s %9.3f %+10.3f %9.3f %+10.3f %10.1f %10.1f\n", c.label.c_str(), step_ms, step_ms - base_step,
                step_cpu, step_cpu - base_cpu, reset_ms, setup);
  }
  std::printf("(reset of none: %.1f ms)\n", base_reset);
  return 0;
}
