// What the driver's copy of the state before each gradient step costs (train/step_snapshot.h):
// seconds per agent.train() step and per StepSnapshot::capture() of the same agent after it, for
// each preset, on a synthetic batch with 6-dim actions (walker); one JSON line per preset with
// the snapshot's size and the capture's share of a step. The first step is an untimed warm-up
// (it also creates the Adam states the captures then copy).
//
//   bench_step_snapshot [steps=3] [presets=debug,small,paper] [threads=2] [agent=hrssm] [device=cpu]
#include <torch/torch.h>

#include <chrono>
#include <cstdio>
#include <sstream>
#include <string>
#include <vector>

#include "agent/agent.h"
#include "common/config.h"
#include "common/process_tuning.h"
#include "nn/matmul.h"
#include "nn/norm.h"
#include "train/driver.h"
#include "train/step_snapshot.h"

namespace {

using Clock = std::chrono::steady_clock;

std::vector<std::string> split(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, ',')) out.push_back(item);
  return out;
}

hrssm::world::Batch random_batch(int64_t b, int64_t t, int64_t a, int64_t size, const torch::Device& device) {
  hrssm::world::Batch batch;
  batch.image = torch::randint(0, 256, {b, t, size, size, 3}, torch::kUInt8).to(device);
  batch.action = (torch::rand({b, t, a}) * 2 - 1).to(device);
  batch.reward = (torch::rand({b, t}) * 2).to(device);
  batch.is_first = torch::zeros({b, t}, torch::kBool);
  batch.is_first.index_put_({torch::indexing::Slice(), 0}, true);
  batch.is_first = batch.is_first.to(device);
  batch.is_terminal = torch::zeros({b, t}, torch::TensorOptions().dtype(torch::kBool).device(device));
  return batch;
}

double seconds_since(const Clock::time_point& start, const torch::Device& device) {
  if (device.is_cuda()) torch::cuda::synchronize();
  return std::chrono::duration<double>(Clock::now() - start).count();
}

void bench(const std::string& preset, const std::string& agent_name, int steps, const torch::Device& device) {
  const hrssm::Config config = hrssm::Config::load({preset}, {"agent=" + agent_name});
  hrssm::nn::set_cpu_matmul(hrssm::nn::parse_cpu_matmul(config.get<std::string>("cpu_matmul")));
  hrssm::nn::set_cpu_norm(hrssm::nn::parse_cpu_norm(config.get<std::string>("cpu_norm")));
  const int64_t a = 6;
  auto agent = hrssm::agent::make_agent(config, a, device);
  const hrssm::world::Batch batch =
      random_batch(config.get<int64_t>("batch_size"), config.get<int64_t>("batch_length"), a,
                   config.get<std::vector<int64_t>>("size")[0], device);
  const hrssm::train::CheckpointParts parts = hrssm::train::checkpoint_parts(*agent);
  hrssm::train::StepSnapshot snapshot;
  double step_s = 0.0, capture_s = 0.0;
  for (int i = 0; i <= steps; ++i) {  // i = 0: warm-up
    auto t0 = Clock::now();
    agent->train(batch);
    const double s = seconds_since(t0, device);
    t0 = Clock::now();
    snapshot.capture(parts);
    const double c = seconds_since(t0, device);
    if (i == 0) continue;
    step_s += s;
    capture_s += c;
  }
  std::printf("{\"preset\": \"%s\", \"agent\": \"%s\", \"device\": \"%s\", \"threads\": %d, \"snapshot_mib\": %.1f, "
              "\"step_s\": %.4f, \"capture_s\": %.5f, \"capture_share\": %.4f}\n",
              preset.c_str(), agent_name.c_str(), device.str().c_str(), torch::get_num_threads(),
              static_cast<double>(snapshot.bytes()) / (1 << 20), step_s / steps, capture_s / steps,
              capture_s / step_s);
  std::fflush(stdout);
}

}  // namespace

int main(int argc, char** argv) {
  hrssm::tune_allocator();
  hrssm::configure_blas_threads();
  const int steps = argc > 1 ? std::stoi(argv[1]) : 3;
  const auto presets = split(argc > 2 ? argv[2] : "debug,small,paper");
  torch::set_num_interop_threads(1);
  torch::set_num_threads(argc > 3 ? std::stoi(argv[3]) : 2);
  const std::string agent = argc > 4 ? argv[4] : "hrssm";
  const torch::Device device(argc > 5 ? argv[5] : "cpu");
  for (const auto& p : presets) bench(p, agent, steps, device);
  return 0;
}
