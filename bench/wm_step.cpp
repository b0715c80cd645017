// Seconds per WorldModel::train_step (dreamerv3) at paper size (B16 T64) and at a small size.
//
//   bench_wm_step [--threads N] [--steps K] [--device cpu|cuda] [--small-only]
//
// Prints one table row per configuration: median and mean seconds over K timed steps after
// one warm-up step.
#include <torch/torch.h>

#include "common/process_tuning.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "world/world_model.h"

using hrssm::world::Batch;
using hrssm::world::WorldModel;
using hrssm::world::WorldModelOptions;

namespace {

struct Args {
  int threads = 0;  // 0: LibTorch default
  int steps = 3;
  std::string device = "cpu";
  bool small_only = false;
};

Args parse(int argc, char** argv) {
  Args a;
  for (int i = 1; i < argc; ++i) {
    const std::string k = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "missing value for %s\n", k.c_str());
        std::exit(2);
      }
      return argv[++i];
    };
    if (k == "--threads") a.threads = std::stoi(value());
    else if (k == "--steps") a.steps = std::stoi(value());
    else if (k == "--device") a.device = value();
    else if (k == "--small-only") a.small_only = true;
    else {
      std::fprintf(stderr, "unknown argument %s\n", k.c_str());
      std::exit(2);
    }
  }
  return a;
}

Batch random_batch(int64_t B, int64_t T, int64_t size, int64_t A) {
  Batch b;
  b.image = torch::randint(0, 256, {B, T, size, size, 3}, torch::kUInt8);
  b.action = torch::rand({B, T, A}) * 2 - 1;
  b.reward = torch::rand({B, T});
  b.is_first = torch::zeros({B, T}, torch::kBool);
  b.is_first.select(1, 0).fill_(true);
  b.is_terminal = torch::zeros({B, T}, torch::kBool);
  return b;
}

void sync(const torch::Device& d) {
  // A host read of a scalar forces queued device work to finish.
  if (d.is_cuda()) torch::zeros({1}, d).sum().item<float>();
}

void run(const char* name, WorldModelOptions o, int64_t B, int64_t T, const Args& args) {
  torch::manual_seed(0);
  WorldModel wm(o);
  const Batch batch = random_batch(B, T, o.encoder.image_size, o.rssm.action_dim);
  wm.train_step(batch);
  sync(o.device);
  std::vector<double> secs;
  for (int i = 0; i < args.steps; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    auto r = wm.train_step(batch);
    r.metrics.at("model_loss").item<float>();  // as a logger would, once per step at most
    sync(o.device);
    secs.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
  std::vector<double> sorted = secs;
  std::sort(sorted.begin(), sorted.end());
  double mean = 0;
  for (double s : secs) mean += s / secs.size();
  int64_t params = 0;
  for (const auto& p : wm.trainable_parameters()) params += p.numel();
  std::printf("| %-6s | %3ld | %3ld | %10ld | %8.4f | %8.4f |\n", name, (long)B, (long)T, (long)params,
              sorted[sorted.size() / 2], mean);
  std::fflush(stdout);
}

}  // namespace

int main(int argc, char** argv) {
  hrssm::tune_allocator();
  hrssm::configure_blas_threads();
  const Args args = parse(argc, argv);
  if (args.threads > 0) torch::set_num_threads(args.threads);
  const torch::Device device(args.device);
  std::printf("device %s, threads %d, %d timed steps\n", args.device.c_str(), torch::get_num_threads(),
              args.steps);
  std::printf("| model  |   B |   T |     params | median s |   mean s |\n");
  std::printf("|--------|-----|-----|------------|----------|----------|\n");
  auto small = WorldModelOptions::small(6);
  small.device = device;
  run("small", small, 16, 64, args);
  if (!args.small_only) {
    auto paper = WorldModelOptions::paper(6);
    paper.device = device;
    run("paper", paper, 16, 64, args);
  }
  return 0;
}
