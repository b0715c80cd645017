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

namespace hrssm::agent {
namespace {

constexpr uint64_t kSeed = 3;
constexpr int64_t kActionDim = 6;  // dmc_walker_walk, the config's task

world::Metrics one_step(const std::string& agent_name) {
  torch::set_num_threads(1);
  Config c = Config::load({"debug"}, {});
  c.set("agent", agent_name);
  c.set("seed", static_cast<int64_t>(kSeed));
  const world::Batch batch = world::synthetic_batch(c.get<int64_t>("batch_size"), c.get<int64_t>("batch_length"),
                                             kActionDim, c.get<std::vector<int64_t>>("env.size").at(0), kSeed);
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
