// Latency of hrssm::Policy::act (include/hrssm/policy.h), the public acting step: an untrained
// agent of a preset is written as a policy file, loaded back with load_policy, and act() is
// timed on random frames with the recurrent state carried (is_first only on the first step).
// Prints one JSON line per preset: median, p90 and mean wall milliseconds per act() call, and
// the median process CPU milliseconds (on a shared machine, wall time also counts the time the
// process waited for a core; with threads=1 the CPU time is the work of the call itself).
// Usage: bench_policy_act [presets=small,paper] [agent=hrssm] [steps=300] [threads=1] [batch=1]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <numeric>
#include <random>
#include <string>
#include <vector>

#include <time.h>
#include <unistd.h>

#include "act_args.h"
#include "api/acting_run.h"
#include "common/config.h"
#include "hrssm/policy.h"

namespace {

using Clock = std::chrono::steady_clock;
namespace fs = std::filesystem;

double cpu_ms() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) * 1e3 + static_cast<double>(t.tv_nsec) * 1e-6;
}

struct Timings {
  std::vector<double> wall, cpu;  // ms per call
};

// Wall and CPU milliseconds of each of `steps` act() calls after 20 untimed ones.
Timings time_act(hrssm::Policy& policy, int batch, int steps) {
  const size_t frame = static_cast<size_t>(policy.height()) * policy.width() * 3;
  std::vector<uint8_t> frames(frame * batch);
  std::mt19937 gen(0);
  for (auto& b : frames) b = static_cast<uint8_t>(gen());
  std::vector<uint8_t> first(batch, 1), later(batch, 0);
  std::vector<float> actions(static_cast<size_t>(batch) * policy.action_dim());
  Timings t;
  for (int i = 0; i < 20 + steps; ++i) {
    const auto t0 = Clock::now();
    const double c0 = cpu_ms();
    policy.act(frames.data(), batch, i == 0 ? first.data() : later.data(), actions.data());
    const double c = cpu_ms() - c0;
    const double dt = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
    if (i < 20) continue;
    t.wall.push_back(dt);
    t.cpu.push_back(c);
  }
  return t;
}

void bench_preset(const std::string& preset, const std::string& agent, int steps, int threads, int batch) {
  const hrssm::Config config =
      hrssm::Config::load({preset}, {"agent=" + agent, "task=cartpole_swingup", "device=cpu"});
  const fs::path file = fs::temp_directory_path() / ("bench_policy_" + preset + "_" + std::to_string(::getpid()) + ".hrssm");
  {
    hrssm::api::ActingRun run = hrssm::api::untrained_acting_run(config, torch::kCPU);
    hrssm::api::write_policy_file(file.string(), run, hrssm::kPolicyFormat);
  }
  hrssm::PolicyOptions options;
  options.threads = threads;
  hrssm::Policy policy = hrssm::load_policy(file.string(), options);
  fs::remove(file);
  Timings t = time_act(policy, batch, steps);
  std::vector<double>& ms = t.wall;
  const double mean = std::accumulate(ms.begin(), ms.end(), 0.0) / static_cast<double>(ms.size());
  std::sort(ms.begin(), ms.end());
  std::sort(t.cpu.begin(), t.cpu.end());
  std::printf("{\"preset\": \"%s\", \"agent\": \"%s\", \"batch\": %d, \"threads\": %d, \"steps\": %d, "
              "\"median_ms\": %.3f, \"p90_ms\": %.3f, \"mean_ms\": %.3f, \"median_cpu_ms\": %.3f}\n",
              preset.c_str(), agent.c_str(), batch, threads, steps, ms[ms.size() / 2], ms[ms.size() * 9 / 10], mean,
              t.cpu[t.cpu.size() / 2]);
  std::fflush(stdout);
}

}  // namespace

int main(int argc, char** argv) {
  const ActArgs args = parse_act_args(argc, argv);
  for (const std::string& preset : args.presets) bench_preset(preset, args.agent, args.steps, args.threads, args.batch);
  return 0;
}
