// Environment throughput: agent steps per second for every task, physics only and with
// rendering, on 1 and 2 threads, next to the raw mj_step and raw render rates of the same model
// measured in the same run (the limits we compare against).
//
//   build/bench_env [--steps N] [--tasks a,b,...] [--action-repeat N] [--quality fast|reference]
//                   [--gl auto|osmesa|egl]
// (the manipulation tasks run at action repeat 1, the reference's; DMC at the default 2)
//
// Prints a Markdown table. "raw mj_step" is converted to agent steps (action_repeat x substeps
// mj_step calls per agent step) so every column has the same unit.
#include <chrono>
#include <cstdio>
#include <cstring>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "common/rng.h"
#include "env/env.h"
#include "env/env_pool.h"
#include "render/renderer.h"

using namespace hrssm;
using Clock = std::chrono::steady_clock;

static double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

struct Options {
  int steps = 1000;
  int action_repeat = 2;
  std::vector<std::string> tasks;
  bool reference = false;
  std::string gl = "auto";
};

static env::EnvConfig config(const Options& o, bool render) {
  env::EnvConfig c;
  c.render = render;
  c.action_repeat = o.action_repeat;
  c.reference_quality = o.reference;
  return c;
}

// Agent steps per second of one env under a random policy.
static double env_rate(const std::string& task, const Options& o, bool render) {
  env::Env e(env::make_task(task), config(o, render), 1);
  Rng rng(2);
  std::vector<float> a(e.action_dim());
  e.reset();
  auto t0 = Clock::now();
  for (int i = 0; i < o.steps; ++i) {
    for (auto& x : a) x = static_cast<float>(rng.uniform(-1, 1));
    e.step(a);
  }
  return o.steps / seconds_since(t0);
}

// Agent steps per second summed over a pool of `n` envs on `threads` threads.
static double pool_rate(const std::string& task, const Options& o, bool render, int n, int threads) {
  env::EnvPool pool(n, threads, [&](int i) { return std::make_unique<env::Env>(env::make_task(task), config(o, render), 10 + i); });
  pool.reset_all();
  Rng rng(3);
  std::vector<float> a(static_cast<size_t>(n) * pool.action_dim());
  const int iters = o.steps / n;
  auto t0 = Clock::now();
  for (int i = 0; i < iters; ++i) {
    for (auto& x : a) x = static_cast<float>(rng.uniform(-1, 1));
    pool.step(a.data());
  }
  return iters * n / seconds_since(t0);
}

// Raw mj_step rate of the same model, in agent-step units; and raw render rate (frames/s).
static void raw_rates(const std::string& task, const Options& o, double& step_rate, double& render_rate) {
  env::Env e(env::make_task(task), config(o, false), 1);
  e.reset();
  mjModel* m = e.physics().m;
  mjData* d = e.physics().d;
  const int per_agent_step = e.n_sub_steps() * e.config().action_repeat;
  const int n = o.steps * per_agent_step;
  auto t0 = Clock::now();
  for (int i = 0; i < n; ++i) mj_step(m, d);
  step_rate = o.steps / seconds_since(t0);

  render::RenderOptions ro;
  ro.reference_quality = o.reference;
  render::SceneRenderer r(ro);
  std::vector<uint8_t> rgb(64 * 64 * 3);
  r.render(m, d, 0, rgb.data());  // context creation outside the timing
  t0 = Clock::now();
  for (int i = 0; i < o.steps; ++i) r.render(m, d, 0, rgb.data());
  render_rate = o.steps / seconds_since(t0);
}

int main(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    std::string a = argv[i];
    auto next = [&] { return i + 1 < argc ? std::string(argv[++i]) : std::string(); };
    if (a == "--steps") o.steps = std::stoi(next());
    else if (a == "--action-repeat") o.action_repeat = std::stoi(next());
    else if (a == "--quality") o.reference = next() == "reference";
    else if (a == "--gl") o.gl = next();
    else if (a == "--tasks") {
      std::stringstream ss(next());
      std::string t;
      while (std::getline(ss, t, ',')) o.tasks.push_back(t);
    } else {
      std::fprintf(stderr, "usage: bench_env [--steps N] [--tasks a,b] [--action-repeat N] [--quality fast|reference] [--gl B]\n");
      return 2;
    }
  }
  render::set_default_backend(render::parse_backend(o.gl));
  if (o.tasks.empty()) o.tasks = env::task_names();
  std::printf("backend %s, quality %s, action repeat %d, %d agent steps per measurement (agent steps/s unless noted)\n\n",
              render::backend_name(render::resolved_backend()), o.reference ? "reference" : "fast", o.action_repeat, o.steps);
  std::printf("| task | raw mj_step | physics 1 env | physics 2 envs/2 thr | raw render (fps) | phys+render 1 env "
              "| phys+render 2 envs/1 thr | phys+render 2 envs/2 thr |\n");
  std::printf("|---|---|---|---|---|---|---|---|\n");
  for (const auto& task : o.tasks) {
    double raw_step = 0, raw_render = 0;
    raw_rates(task, o, raw_step, raw_render);
    const double phys1 = env_rate(task, o, false);
    const double phys2 = pool_rate(task, o, false, 2, 2);
    const double full1 = env_rate(task, o, true);
    const double full21 = pool_rate(task, o, true, 2, 1);
    const double full22 = pool_rate(task, o, true, 2, 2);
    std::printf("| %s | %.0f | %.0f | %.0f | %.0f | %.0f | %.0f | %.0f |\n", task.c_str(), raw_step, phys1, phys2,
                raw_render, full1, full21, full22);
    std::fflush(stdout);
  }
  return 0;
}
