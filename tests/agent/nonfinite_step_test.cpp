// A NaN in the training batch: the world-model step and the actor-critic step are skipped and
// every parameter, EMA target and optimiser state stays bit for bit what it was; the next clean
// batch trains as usual.
#include <gtest/gtest.h>
#include <torch/torch.h>

#include <limits>

#include "agent/agent.h"
#include "common/config.h"
#include "nn/grad.h"

namespace hrssm::agent {
namespace {

// Every parameter and buffer of the agent (world model with its EMA targets, actor, critic,
// slow critic, return normaliser), cloned.
std::vector<torch::Tensor> snapshot(Agent& agent) {
  std::vector<torch::Tensor> out;
  for (const auto& [name, module] : agent.checkpoint_modules()) {
    for (const auto& p : module->parameters()) out.push_back(p.detach().clone());
    for (const auto& b : module->buffers()) out.push_back(b.detach().clone());
  }
  return out;
}

// Adam's per-parameter state: how many parameters have one (0 before the first step).
size_t adam_states(Agent& agent) {
  size_t n = 0;
  for (const auto& [name, opt] : agent.checkpoint_optimizers()) n += opt->state().size();
  return n;
}

bool same(const std::vector<torch::Tensor>& a, const std::vector<torch::Tensor>& b) {
  if (a.size() != b.size()) return false;
  for (size_t i = 0; i < a.size(); ++i)
    if (!torch::equal(a[i], b[i])) return false;
  return true;
}

TEST(NonfiniteStep, ANanRewardSkipsTheWholeStepAndChangesNothing) {
  // The reward enters the reward loss, and HRSSM's bisimulation loss (its reward distances).
  const std::vector<std::pair<std::string, std::vector<std::string>>> cases = {
      {"hrssm", {"model:reward", "model:simsr"}}, {"dreamerv3", {"model:reward"}}};
  for (const auto& [name, expected] : cases) {
    SCOPED_TRACE(name);
    const Config c = Config::load({"debug"}, {"agent=" + name, "env.size=[16, 16]"});
    auto agent = make_agent(c, 2, torch::kCPU);
    world::Batch bad = world::synthetic_batch(2, 8, 2, 16, 1);
    bad.reward.index_put_({0, 3}, std::numeric_limits<float>::quiet_NaN());
    const auto before = snapshot(*agent);
    agent->train(bad);
    EXPECT_EQ(agent->nonfinite(), expected);
    EXPECT_TRUE(same(snapshot(*agent), before));
    EXPECT_EQ(adam_states(*agent), 0u);  // no optimiser took a step

    agent->train(world::synthetic_batch(2, 8, 2, 16, 2));
    EXPECT_TRUE(agent->nonfinite().empty());
    EXPECT_FALSE(same(snapshot(*agent), before));
    EXPECT_GT(adam_states(*agent), 0u);
  }
}

TEST(NonfiniteStep, AllFiniteChecksEveryDefinedTensor) {
  EXPECT_TRUE(nn::all_finite({torch::ones({3}), torch::Tensor()}));
  EXPECT_TRUE(nn::all_finite({}));
  EXPECT_FALSE(nn::all_finite({torch::ones({3}), torch::tensor({1.0f, INFINITY})}));
  EXPECT_FALSE(nn::all_finite({torch::tensor(NAN)}));
}

}  // namespace
}  // namespace hrssm::agent
