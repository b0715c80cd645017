// Seconds per gradient step, world model and actor-critic timed separately, for each agent (e.g.
// hrssm vs dreamerv3), preset (batch size and length from the preset) and LibTorch thread count,
// on a synthetic batch with 6-dim actions (walker); one JSON line per case with the process's peak
// RSS so far. The first step of each case is an untimed warm-up. The line also gives the products'
// GFLOP per step (matrix products and convolutions, forward and backward, as nn/matmul.h counts
// them) and the rate they ran at over the whole step, to set against bench_gemm's.
//
//   bench_train_step [steps=3] [presets=paper,small] [threads=1,2] [device=cpu]
//                    [agents=dreamerv3,hrssm] [overrides="k=v;k=v"]
//
// BENCH_TRACE=prefix: after the timed steps, one more step of each case runs under LibTorch's
// profiler and writes a Chrome trace to prefix-AGENT-THREADS.json (bench/trace_summary.py sums it
// per op). That step is not in the timings.
#include <ATen/record_function.h>
#include <torch/torch.h>
#include <torch/version.h>
// LibTorch 2.x's profiler is Kineto's; 1.13's legacy one writes the same Chrome trace format.
#if TORCH_VERSION_MAJOR >= 2
#include <torch/csrc/autograd/profiler_kineto.h>
#else
#include <torch/csrc/autograd/profiler_legacy.h>
#endif

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "agent/agent.h"
#include "common/process_tuning.h"
#include "common/config.h"
#include "nn/cuda_setup.h"
#include "nn/matmul.h"
#include "nn/norm.h"
#include "train/machine_stats.h"

namespace {

using Clock = std::chrono::steady_clock;

std::vector<std::string> split(const std::string& s, char sep = ',') {
  std::vector<std::string> out;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, sep)) out.push_back(item);
  return out;
}

double peak_rss_mib() { return static_cast<double>(hrssm::train::process_memory().peak_rss_bytes) / (1 << 20); }

hrssm::world::Batch random_batch(int64_t b, int64_t t, int64_t a, int64_t size) {
  hrssm::world::Batch batch;
  batch.image = torch::randint(0, 256, {b, t, size, size, 3}, torch::kUInt8);
  batch.action = torch::rand({b, t, a}) * 2 - 1;
  batch.reward = torch::rand({b, t}) * 2;
  batch.is_first = torch::zeros({b, t}, torch::kBool);
  batch.is_first.index_put_({torch::indexing::Slice(), 0}, true);
  batch.is_terminal = torch::zeros({b, t}, torch::kBool);
  return batch;
}

// While alive, LibTorch's profiler records; the Chrome trace goes to `path` at the end.
#if TORCH_VERSION_MAJOR >= 2
class TraceFile {
 public:
  TraceFile(std::string path, const torch::Device& device) : path_(std::move(path)) {
    namespace prof = torch::autograd::profiler;
    std::set<torch::profiler::impl::ActivityType> activities{torch::profiler::impl::ActivityType::CPU};
    if (device.is_cuda()) activities.insert(torch::profiler::impl::ActivityType::CUDA);
    const torch::profiler::impl::ProfilerConfig config(torch::profiler::impl::ProfilerState::KINETO);
    prof::prepareProfiler(config, activities);
    prof::enableProfiler(config, activities);
  }
  ~TraceFile() { torch::autograd::profiler::disableProfiler()->save(path_); }

 private:
  std::string path_;
};
#else
class TraceFile {
 public:
  TraceFile(const std::string& path, const torch::Device&) : profile_(path) {}

 private:
  torch::autograd::profiler::RecordProfile profile_;
};
#endif

double sync_seconds(const Clock::time_point& start, const torch::Device& device) {
  if (device.is_cuda()) torch::cuda::synchronize();
  return std::chrono::duration<double>(Clock::now() - start).count();
}

void bench(const std::string& preset, int threads, int steps, const torch::Device& device, const std::string& agent_name,
           std::vector<std::string> overrides) {
  torch::set_num_threads(threads);
  overrides.insert(overrides.begin(), "agent=" + agent_name);
  const hrssm::Config config = hrssm::Config::load({preset}, overrides);
  // As `hrssm train` runs on a GPU (cli/run_setup.cpp); the CPU's timings stay comparable with
  // earlier ones.
  if (device.is_cuda()) at::globalContext().setDeterministicAlgorithms(config.get<bool>("deterministic_run"), true);
  hrssm::nn::set_cpu_matmul(hrssm::nn::parse_cpu_matmul(config.get<std::string>("cpu_matmul")));
  hrssm::nn::set_cpu_norm(hrssm::nn::parse_cpu_norm(config.get<std::string>("cpu_norm")));
  const int64_t a = 6;  // walker
  auto agent = hrssm::agent::make_agent(config, a, device);
  const int64_t b = config.get<int64_t>("batch_size"), t = config.get<int64_t>("batch_length");
  const int64_t size = config.get<std::vector<int64_t>>("size")[0];
  const hrssm::world::Batch batch = random_batch(b, t, a, size);
  auto& model = agent->world_model();
  auto& behavior = agent->behavior();
  double wm = 0.0, ac = 0.0;
  int64_t wm_flops = 0, ac_flops = 0;
  double wm_peak_rss = 0.0;  // after the first world-model half: which half sets the peak
  for (int i = 0; i <= steps; ++i) {  // step 0 is a warm-up
    if (i == 1) hrssm::nn::set_flop_counting(true);
    auto t0 = Clock::now();
    const int64_t f0 = hrssm::nn::counted_flops();
    hrssm::world::TrainResult r = model.train_step(batch);
    const double wm_s = sync_seconds(t0, device);
    const int64_t f1 = hrssm::nn::counted_flops();
    if (i == 0) wm_peak_rss = peak_rss_mib();
    t0 = Clock::now();
    behavior->train(model, r.start);
    const double ac_s = sync_seconds(t0, device);
    if (i > 0) {
      wm += wm_s;
      ac += ac_s;
      wm_flops += f1 - f0;
      ac_flops += hrssm::nn::counted_flops() - f1;
    }
  }
  hrssm::nn::set_flop_counting(false);
  const double wm_gflop = 1e-9 * static_cast<double>(wm_flops) / steps;
  const double ac_gflop = 1e-9 * static_cast<double>(ac_flops) / steps;
  if (const char* trace = std::getenv("BENCH_TRACE")) {
    const std::string path = std::string(trace) + "-" + agent_name + "-" + std::to_string(threads) + ".json";
    TraceFile profile(path, device);
    hrssm::world::TrainResult r;
    {
      RECORD_USER_SCOPE("world_model");
      r = model.train_step(batch);
    }
    RECORD_USER_SCOPE("actor_critic");
    behavior->train(model, r.start);
    if (device.is_cuda()) torch::cuda::synchronize();
  }
  std::printf("{\"preset\": \"%s\", \"agent\": \"%s\", \"device\": \"%s\", \"threads\": %d, \"batch\": [%lld, %lld], "
              "\"wm_s_per_step\": %.4f, \"ac_s_per_step\": %.4f, \"total_s_per_step\": %.4f, \"peak_rss_mib\": %.0f, "
              "\"peak_rss_after_first_wm_mib\": %.0f, \"wm_gflop_per_step\": %.2f, \"ac_gflop_per_step\": %.2f, "
              "\"gflop_per_s\": %.1f}\n",
              preset.c_str(), agent_name.c_str(), device.str().c_str(), threads, static_cast<long long>(b),
              static_cast<long long>(t), wm / steps, ac / steps, (wm + ac) / steps, peak_rss_mib(), wm_peak_rss,
              wm_gflop, ac_gflop, (wm_gflop + ac_gflop) * steps / (wm + ac));
  std::fflush(stdout);
}

}  // namespace

int main(int argc, char** argv) {
  hrssm::nn::set_cublas_workspace_default();  // before the first CUDA operation
  hrssm::nn::print_each_warning_once();
  hrssm::tune_allocator();
  hrssm::configure_blas_threads();
  const int steps = argc > 1 ? std::stoi(argv[1]) : 3;
  const auto presets = split(argc > 2 ? argv[2] : "paper,small");
  const auto threads = split(argc > 3 ? argv[3] : "1,2");
  const torch::Device device(argc > 4 ? argv[4] : "cpu");
  const auto agents = split(argc > 5 ? argv[5] : "dreamerv3,hrssm");
  const auto overrides = argc > 6 ? split(argv[6], ';') : std::vector<std::string>{};
  torch::set_num_interop_threads(1);
  for (const auto& p : presets)
    for (const auto& agent : agents)
      for (const auto& n : threads) bench(p, std::stoi(n), steps, device, agent, overrides);
  return 0;
}
