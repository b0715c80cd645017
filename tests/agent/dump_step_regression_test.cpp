// Pins one training step of dreamerv3 and hrssm (debug preset, seed 3, the synthetic batch of
// `hrssm debug dump-step --synthetic`) to the losses the two agents gave before DreamerV3 and
// HRSSM shared one world model. The tolerance (1e-4 relative) absorbs other CPUs' BLAS kernels,
// not a changed loss.
#include <gtest/gtest.h>
#include <torch/torch.h>

#include <cmath>
#include <map>
#include <string>
#include <vector>

#include "agent/agent.h"
#include "common/config.h"
#include "common/rng.h"

namespace hrssm::agent {
namespace {

constexpr uint64_t kSeed = 3;
constexpr int64_t kActionDim = 6;  // dmc_walker_walk, the config's task

// The batch of cmd_debug.cpp's synthetic_batch (kept in step with it by the dump-step parity
// references): random images, actions in [-1.5, 1.5], rewards in [0, 2], episode starts at t = 0
// and in the middle of the second sequence.
world::Batch synthetic_batch(int64_t B, int64_t T, int64_t A, int64_t size, uint64_t seed) {
  Rng rng = Rng(seed).fork("dump_batch");
  std::vector<uint8_t> pixels(static_cast<size_t>(B * T * size * size * 3));
  for (auto& p : pixels) p = static_cast<uint8_t>(rng.randint(256));
  std::vector<float> actions(static_cast<size_t>(B * T * A)), rewards(static_cast<size_t>(B * T));
  for (auto& a : actions) a = static_cast<float>(rng.uniform(-1.5, 1.5));
  for (auto& r : rewards) r = static_cast<float>(rng.uniform(0.0, 2.0));
  world::Batch b;
  b.image = torch::from_blob(pixels.data(), {B, T, size, size, 3}, torch::kUInt8).clone();
  b.action = torch::from_blob(actions.data(), {B, T, A}, torch::kFloat32).clone();
  b.reward = torch::from_blob(rewards.data(), {B, T}, torch::kFloat32).clone();
  b.is_first = torch::zeros({B, T}, torch::kBool);
  b.is_first.select(1, 0).fill_(true);
  if (B > 1 && T > 2) b.is_first[1][T / 2] = true;
  b.action.masked_fill_(b.is_first.unsqueeze(-1), 0.0);
  b.reward.masked_fill_(b.is_first, 0.0);
  b.is_terminal = torch::zeros({B, T}, torch::kBool);
  return b;
}

world::Metrics one_step(const std::string& agent_name) {
  torch::set_num_threads(1);
  Config c = Config::load({"debug"}, {});
  c.set("agent", agent_name);
  c.set("seed", static_cast<int64_t>(kSeed));
  const world::Batch batch = synthetic_batch(c.get<int64_t>("batch_size"), c.get<int64_t>("batch_length"),
                                             kActionDim, c.get<std::vector<int64_t>>("size").at(0), kSeed);
  auto agent = make_agent(c, kActionDim, torch::kCPU);
  return agent->train(batch);
}

void expect_losses(const std::string& agent_name, const std::map<std::string, double>& expected) {
  const world::Metrics m = one_step(agent_name);
  for (const auto& [key, value] : expected) {
    ASSERT_TRUE(m.count(key)) << agent_name << " has no metric " << key;
    const double got = m.at(key).item<double>();
    EXPECT_NEAR(got, value, 1e-4 * std::max(std::abs(value), 1e-3)) << agent_name << " " << key;
  }
}

TEST(DumpStepRegression, DreamerV3LossesOfTheDebugPreset) {
  expect_losses("dreamerv3", {
      {"model_loss", 1492.21411},
      {"kl", 0.760223567},
      {"dyn_loss", 1.04615605},
      {"rep_loss", 1.04615605},
      {"image_loss", 1485.10779},
      {"reward_loss", 5.54126358},
      {"cont_loss", 0.937358737},
      {"model_grad_norm", 1650.44128},
      {"actor_loss", -0.000983645674},
      {"value_loss", 4.65114975},
  });
}

TEST(DumpStepRegression, HrssmLossesOfTheDebugPreset) {
  expect_losses("hrssm", {
      {"model_loss", 8.60171223},
      {"kl", 0.626146913},
      {"dyn_loss", 1.00804055},
      {"rep_loss", 1.00804055},
      {"reward_loss", 5.54126358},
      {"cont_loss", 0.57948786},
      {"mbr_loss", 1.51447153},
      {"simsr_loss", 0.361664742},
      {"mask_fraction", 0.498657227},
      {"model_grad_norm", 6.92022657},
      {"actor_loss", -0.00114804762},
      {"value_loss", 5.4075017},
  });
}

}  // namespace
}  // namespace hrssm::agent
