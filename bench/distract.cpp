// Per-frame overhead of each distraction mode over `none` (walker_walk, 64x64, action repeat 2).
//
// For every mode: one env, a few warm-up steps, then timed agent steps (render included),
// alternating in blocks with an undistracted env so that machine-load drift hits both alike,
// and timed resets (DMC-GB colour modes restyle the model at every reset). Overhead = mode - none.
// Usage: bench_distract [steps=300] [resets=3] [task=walker_walk] [only modes whose label contains this]
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <string>
#include <vector>

#include "common/rng.h"
#include "distract/spec.h"
#include "env/env.h"

using hrssm::Rng;
namespace env = hrssm::env;
namespace distract = hrssm::distract;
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
  add("distracting_cs (sky 128)", "distracting_cs", [](auto& s) { s.sky_size = 128; });
  add("distracting_cs (sky 256)", "distracting_cs", none);
  add("distracting_cs (sky 800)", "distracting_cs", [](auto& s) { s.sky_size = 800; });
  add("images", "images", none);
  add("none (noise check)", "none", none);
  return out;
}

double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

// Process CPU time (all threads: the GL rasteriser's and the decode thread's included). On a
// shared machine it is steadier than wall time.
double cpu_ms() { return 1000.0 * std::clock() / CLOCKS_PER_SEC; }

}  // namespace

// Steps an env with random actions; returns (wall ms, cpu ms) of n agent steps.
struct Stepper {
  env::Env& env;
  Rng rng{2};
  std::vector<float> a = std::vector<float>(env.action_dim());
  std::pair<double, double> run(int n) {
    const auto t0 = Clock::now();
    const double c0 = cpu_ms();
    for (int i = 0; i < n; ++i) {
      for (float& x : a) x = static_cast<float>(rng.uniform(-1, 1));
      env.step(a);
    }
    return {ms_since(t0), cpu_ms() - c0};
  }
};

int main(int argc, char** argv) {
  const int steps = argc > 1 ? std::atoi(argv[1]) : 300;
  const int resets = argc > 2 ? std::atoi(argv[2]) : 3;
  const std::string task = argc > 3 ? argv[3] : "walker_walk";
  const std::string filter = argc > 4 ? argv[4] : "";
  constexpr int kBlock = 20;  // the mode and the baseline alternate in blocks: load drift cancels
  env::EnvConfig cfg;
  cfg.width = cfg.height = 64;
  std::printf("task %s, 64x64, %d agent steps per mode (paired with none in blocks of %d), %d resets\n",
              task.c_str(), steps, kBlock, resets);
  std::printf("%-30s %9s %9s %10s %10s %10s %10s\n", "mode", "step ms", "none ms", "overhead", "cpu ovh",
              "reset ms", "setup ms");
  env::Env base(env::make_task(task), cfg, 1);
  base.reset();
  Stepper base_steps{base};
  for (const Case& c : cases()) {
    if (c.label.find(filter) == std::string::npos) continue;
    const auto t_setup = Clock::now();
    env::Env e(env::make_task(task), cfg, 1);
    e.set_hook(distract::make_distraction(c.spec, e.task(), 1));
    e.reset();
    const double setup = ms_since(t_setup);
    Stepper mode_steps{e};
    mode_steps.run(10);
    base_steps.run(10);
    double wall_m = 0, cpu_m = 0, wall_b = 0, cpu_b = 0;
    for (int done = 0; done < steps; done += kBlock) {
      const auto [wb, cb] = base_steps.run(kBlock);
      const auto [wm, cm] = mode_steps.run(kBlock);
      wall_b += wb, cpu_b += cb, wall_m += wm, cpu_m += cm;
    }
    const int n = (steps + kBlock - 1) / kBlock * kBlock;
    const auto t0 = Clock::now();
    for (int i = 0; i < resets; ++i) e.reset();
    const double reset_ms = ms_since(t0) / resets;
    std::printf("%-30s %9.3f %9.3f %+10.3f %+10.3f %10.1f %10.1f\n", c.label.c_str(), wall_m / n, wall_b / n,
                (wall_m - wall_b) / n, (cpu_m - cpu_b) / n, reset_ms, setup);
    std::fflush(stdout);
  }
  return 0;
}
