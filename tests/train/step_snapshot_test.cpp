// StepSnapshot (train/step_snapshot.h): a copy taken before a gradient step gives back, bit for
// bit, every parameter, buffer and Adam state of the agent as it was, and drops the Adam states
// that the step created.
#include <gtest/gtest.h>

#include <torch/torch.h>

#include <map>
#include <type_traits>
#include <vector>

#include "agent/agent.h"
#include "support/driver_run.h"
#include "train/driver.h"
#include "train/step_snapshot.h"

namespace hrssm::train {
namespace {

world::Batch small_batch() {
  world::Batch b;
  b.image = torch::randint(0, 256, {2, 8, 16, 16, 3}, torch::kUInt8);
  b.action = torch::rand({2, 8, 1}) * 2 - 1;
  b.reward = torch::rand({2, 8});
  b.is_first = torch::zeros({2, 8}, torch::kBool);
  b.is_first.index_put_({torch::indexing::Slice(), 0}, true);
  b.is_terminal = torch::zeros({2, 8}, torch::kBool);
  return b;
}

using StateKey = std::decay_t<decltype(std::declval<torch::optim::Optimizer&>().state())>::key_type;

// Every tensor a checkpoint holds, copied; Adam states by their optimiser and key.
struct Copy {
  std::vector<torch::Tensor> tensors;
  std::vector<std::map<StateKey, std::vector<torch::Tensor>>> adam;
};

Copy copy_of(const CheckpointParts& parts) {
  Copy c;
  for (const auto& m : parts.modules) {
    for (const auto& p : m.second->parameters()) c.tensors.push_back(p.detach().clone());
    for (const auto& b : m.second->buffers())
      if (b.defined()) c.tensors.push_back(b.clone());
  }
  for (const auto& o : parts.optimizers) {
    c.adam.emplace_back();
    for (const auto& entry : o.second->state()) {
      const auto& adam = static_cast<const torch::optim::AdamParamState&>(*entry.second);
      c.adam.back()[entry.first] = {torch::tensor(adam.step()), adam.exp_avg().clone(), adam.exp_avg_sq().clone()};
    }
  }
  return c;
}

bool same(const std::vector<torch::Tensor>& a, const std::vector<torch::Tensor>& b) {
  if (a.size() != b.size()) return false;
  for (size_t i = 0; i < a.size(); ++i)
    if (!torch::equal(a[i], b[i])) return false;
  return true;
}

bool same(const Copy& a, const Copy& b) {
  if (!same(a.tensors, b.tensors) || a.adam.size() != b.adam.size()) return false;
  for (size_t k = 0; k < a.adam.size(); ++k) {
    if (a.adam[k].size() != b.adam[k].size()) return false;
    for (const auto& [key, tensors] : a.adam[k])
      if (!b.adam[k].count(key) || !same(tensors, b.adam[k].at(key))) return false;
  }
  return true;
}

size_t adam_states(const Copy& c) {
  size_t n = 0;
  for (const auto& m : c.adam) n += m.size();
  return n;
}

TEST(StepSnapshot, RestoresTheStateFromBeforeEachStep) {
  torch::manual_seed(7);
  const Config config = debug_config(400);
  auto agent = agent::make_agent(config, 1, torch::kCPU);
  const CheckpointParts parts = checkpoint_parts(*agent);
  const world::Batch batch = small_batch();
  StepSnapshot snapshot;
  EXPECT_FALSE(snapshot.captured());
  EXPECT_THROW(snapshot.restore(parts), std::logic_error);

  // The first step creates the Adam states; undoing it drops them again.
  const Copy initial = copy_of(parts);
  ASSERT_EQ(adam_states(initial), 0u);
  snapshot.capture(parts);
  agent->train(batch);
  ASSERT_TRUE(agent->nonfinite().empty());
  const Copy after_one = copy_of(parts);
  ASSERT_GT(adam_states(after_one), 0u);
  ASSERT_FALSE(same(after_one, initial));
  snapshot.restore(parts);
  EXPECT_TRUE(same(copy_of(parts), initial));

  // A later step: the copy refilled in place holds the moments and step counts of step one.
  agent->train(batch);
  const Copy one = copy_of(parts);
  snapshot.capture(parts);
  EXPECT_GT(snapshot.bytes(), 0);
  agent->train(batch);
  ASSERT_FALSE(same(copy_of(parts), one));
  snapshot.restore(parts);
  EXPECT_TRUE(same(copy_of(parts), one));
  // The restored tensors are the live ones (written in place), not the snapshot's own.
  agent->train(batch);
  snapshot.restore(parts);
  EXPECT_TRUE(same(copy_of(parts), one));
}

TEST(LastGoodState, KeepsTheStateBeforeTheLastChangeAcrossSkippedSteps) {
  torch::nn::Linear net(1, 1);
  CheckpointParts parts;
  parts.modules = {{"net", net.get()}};
  const auto set_weight = [&](double v) {
    torch::NoGradGuard no_grad;
    net->weight.fill_(v);
  };
  const auto good_weight = [&](const LastGoodState& g) {
    g.last_good()->state.restore(parts);
    return net->weight.item<double>();
  };
  LastGoodState good;
  set_weight(0);
  EXPECT_EQ(good.last_good(), nullptr);
  int64_t step = 0;
  // One gradient step that leaves `weight`, or changes nothing when not `changed` (skipped whole).
  const auto run_step = [&](double weight, bool changed) {
    good.before_step(parts, {step, 0, 10 * step});
    if (changed) set_weight(weight);
    ++step;
    good.after_step(changed);
  };
  run_step(1, true);
  EXPECT_EQ(good_weight(good), 0);
  set_weight(1);
  run_step(2, true);
  EXPECT_EQ(good_weight(good), 1);
  EXPECT_EQ(good.last_good()->counters.gradient_steps, 1);
  set_weight(2);
  run_step(0, false);  // skipped: the state before step 2 (which made the weight 2) stays
  run_step(0, false);
  EXPECT_EQ(good_weight(good), 1);
  EXPECT_EQ(good.last_good()->counters.gradient_steps, 1);
  set_weight(2);
  run_step(3, true);  // after skips: the state before it is the one the skips left
  EXPECT_EQ(good_weight(good), 2);
  EXPECT_EQ(good.last_good()->counters.gradient_steps, 4);
  EXPECT_EQ(good.last_good()->counters.frames, 40);
  set_weight(3);
  // A step that breaks midway (no after_step): the weights it started from may be what broke
  // it, so the state before the last step that changed the model, as between steps.
  good.before_step(parts, {5, 0, 50});
  set_weight(4);
  EXPECT_EQ(good_weight(good), 2);
  EXPECT_EQ(good.last_good()->counters.gradient_steps, 4);
}

TEST(LastGoodState, AFirstStepThatBreaksMidwayGoesBackToTheStartingState) {
  torch::nn::Linear net(1, 1);
  CheckpointParts parts;
  parts.modules = {{"net", net.get()}};
  {
    torch::NoGradGuard no_grad;
    net->weight.fill_(7);
  }
  LastGoodState good;
  good.before_step(parts, {0, 0, 100});
  {
    torch::NoGradGuard no_grad;
    net->weight.fill_(8);  // the step's first update, then it breaks
  }
  ASSERT_NE(good.last_good(), nullptr);
  good.last_good()->state.restore(parts);
  EXPECT_EQ(net->weight.item<double>(), 7);
  EXPECT_EQ(good.last_good()->counters.frames, 100);
}

}  // namespace
}  // namespace hrssm::train
