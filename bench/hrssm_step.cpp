// Seconds per gradient step of `hrssm` vs `dreamerv3` (world model and actor-critic timed
// separately) at the `paper` and `small` presets on synthetic batches, 6-dim actions.
// Usage: bench_hrssm_step [steps=3] [threads=0 (LibTorch default)] [presets=paper,small]
//                         [agents=hrssm,dreamerv3] [device=cpu]
#include <torch/torch.h>

#include "common/process_tuning.h"

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <string>
#include <vector>

#include "agent/agent.h"
#include "common/rng.h"
#include "train/config.h"
#include "world/types.h"

using namespace hrssm;
using Clock = std::chrono::steady_clock;

namespace {

std::vector<std::string> split(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream in(s);
  for (std::string item; std::getline(in, item, ',');)
    if (!item.empty()) out.push_back(item);
  return out;
}

world::Batch random_batch(int64_t B, int64_t T, int64_t A, int64_t size) {
  world::Batch b;
  b.image = torch::randint(0, 256, {B, T, size, size, 3}, torch::kLong).to(torch::kUInt8);
  b.action = torch::rand({B, T, A}) * 2 - 1;
  b.reward = torch::rand({B, T}) * 2;
  b.is_first = torch::zeros({B, T}, torch::kBool);
  b.is_first.select(1, 0).fill_(true);
  b.is_terminal = torch::zeros({B, T}, torch::kBool);
  return b;
}

double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

void sync(const torch::Device& d) {
  if (d.is_cuda()) torch::cuda::synchronize();
}

}  // namespace

int main(int argc, char** argv) {
  hrssm::tune_allocator();
  hrssm::configure_blas_threads();
  const int steps = argc > 1 ? std::atoi(argv[1]) : 3;
  const int threads = argc > 2 ? std::atoi(argv[2]) : 0;
  const auto presets = split(argc > 3 ? argv[3] : "paper,small");
  const auto agents = split(argc > 4 ? argv[4] : "hrssm,dreamerv3");
  const torch::Device device(argc > 5 ? argv[5] : "cpu");
  if (threads > 0) torch::set_num_threads(threads);
  torch::set_num_interop_threads(1);
  std::printf("threads %d, device %s, %d timed steps after 1 warm-up\n", torch::get_num_threads(),
              device.str().c_str(), steps);
  std::printf("%-8s %-12s %5s %5s %12s %12s %12s\n", "preset", "agent", "B", "T", "wm s/step", "ac s/step",
              "total s/step");
  for (const auto& preset : presets) {
    for (const auto& name : agents) {
      train::Config config = train::Config::load({preset});
      config.set("agent", name);
      const int64_t B = config.get<int64_t>("batch_size"), T = config.get<int64_t>("batch_length");
      const int64_t size = config.get<std::vector<int64_t>>("size").at(0);
      const int64_t A = 6;
      auto agent = agent::make_agent(config, A, device);
      torch::manual_seed(0);
      const world::Batch batch = random_batch(B, T, A, size);
      double wm_total = 0, ac_total = 0;
      for (int k = 0; k <= steps; ++k) {
        auto t0 = Clock::now();
        world::TrainResult r = agent->world_model().train_step(batch);
        sync(device);
        const double wm = seconds_since(t0);
        t0 = Clock::now();
        agent->behavior()->train(agent->world_model(), r.start);
        sync(device);
        const double ac = seconds_since(t0);
        if (k > 0) {  // the first step pays for allocator warm-up
          wm_total += wm;
          ac_total += ac;
        }
      }
      std::printf("%-8s %-12s %5lld %5lld %12.3f %12.3f %12.3f\n", preset.c_str(), name.c_str(),
                  static_cast<long long>(B), static_cast<long long>(T), wm_total / steps, ac_total / steps,
                  (wm_total + ac_total) / steps);
      std::fflush(stdout);
    }
  }
  return 0;
}
