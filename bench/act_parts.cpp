// Where the time of one acting step goes: the parts of Agent::policy (agent/agent.cpp) timed
// one by one at batch N under InferenceMode on an untrained agent of a preset — the encoder
// (uint8 frame to embedding), the RSSM's posterior step and the actor's mode — next to the
// whole call. Prints one JSON line per preset with the median microseconds of each part.
// Usage: bench_act_parts [presets=small,paper] [agent=hrssm] [steps=300] [threads=1] [batch=1]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "act_args.h"
#include "agent/agent.h"
#include "common/config.h"
#include "common/process_tuning.h"
#include "world/world_model.h"

namespace {

using Clock = std::chrono::steady_clock;

template <class F>
double median_us(int steps, F&& f) {
  for (int i = 0; i < 20; ++i) f();
  std::vector<double> us;
  us.reserve(steps);
  for (int i = 0; i < steps; ++i) {
    const auto t0 = Clock::now();
    f();
    us.push_back(std::chrono::duration<double, std::micro>(Clock::now() - t0).count());
  }
  std::sort(us.begin(), us.end());
  return us[us.size() / 2];
}

void bench_preset(const std::string& preset, const std::string& agent_name, int steps, int batch) {
  const hrssm::Config config =
      hrssm::Config::load({preset}, {"agent=" + agent_name, "task=cartpole_swingup", "device=cpu"});
  constexpr int64_t kActionDim = 1;  // cartpole
  auto agent = hrssm::agent::make_agent(config, kActionDim, torch::kCPU);
  hrssm::world::WorldModel& model = agent->world_model();
  const int64_t size = config.get<std::vector<int64_t>>("env.size").at(0);
  const torch::Tensor image = torch::randint(0, 256, {batch, size, size, 3}, torch::kUInt8);
  const torch::Tensor first = torch::zeros({batch}, torch::kUInt8);

  c10::InferenceMode inference;
  hrssm::agent::PolicyState state;
  agent->policy(image, torch::ones({batch}, torch::kUInt8), state, false);
  const torch::Tensor embed = model.embed(image);
  const hrssm::world::State post = agent->observe(embed, first, state);

  const double whole = median_us(steps, [&] { agent->policy(image, first, state, false); });
  const double encoder = median_us(steps, [&] { model.embed(image); });
  const double posterior = median_us(steps, [&] { model.obs_step(state.latent, state.action, embed, first.to(torch::kBool), true); });
  const double actor = median_us(steps, [&] { agent->behavior()->actor->dist(hrssm::world::feat(post)).mode(); });
  std::printf("{\"preset\": \"%s\", \"agent\": \"%s\", \"batch\": %d, \"policy_us\": %.1f, \"encoder_us\": %.1f, "
              "\"obs_step_us\": %.1f, \"actor_us\": %.1f}\n",
              preset.c_str(), agent_name.c_str(), batch, whole, encoder, posterior, actor);
  std::fflush(stdout);
}

}  // namespace

int main(int argc, char** argv) {
  const ActArgs args = parse_act_args(argc, argv);
  hrssm::tune_allocator();
  hrssm::configure_blas_threads();
  torch::set_num_threads(args.threads);
  for (const std::string& preset : args.presets) bench_preset(preset, args.agent, args.steps, args.batch);
  return 0;
}
