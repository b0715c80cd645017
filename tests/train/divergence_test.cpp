// A run that diverges (learning rates of 1e30: the first update makes the weights unusable)
// leaves the state from before the step that broke it as checkpoint.pt, and a resume with sane
// rates trains on from it.
#include <gtest/gtest.h>
#include <unistd.h>

#include <torch/torch.h>

#include <filesystem>
#include <vector>

#include "agent/agent.h"
#include "support/driver_run.h"
#include "train/checkpoint.h"
#include "train/driver.h"

namespace hrssm::train {
namespace {

namespace fs = std::filesystem;

const std::vector<std::string> kHugeRates = {"model.lr=1e30", "actor.lr=1e30", "critic.lr=1e30"};

std::vector<torch::Tensor> weights_of(agent::Agent& agent) {
  std::vector<torch::Tensor> out;
  for (const auto& m : agent.checkpoint_modules()) {
    for (const auto& p : m.second->parameters()) out.push_back(p.detach().clone());
    for (const auto& b : m.second->buffers())
      if (b.defined()) out.push_back(b.clone());
  }
  return out;
}

bool all_finite(const std::vector<torch::Tensor>& tensors) {
  for (const auto& t : tensors)
    if (t.is_floating_point() && !torch::isfinite(t).all().item<bool>()) return false;
  return true;
}

class DivergenceTest : public ::testing::Test {
 protected:
  void SetUp() override {
    logdir_ = fs::temp_directory_path() / ("hrssm_divergence_test_" + std::to_string(::getpid()));
    fs::remove_all(logdir_);
  }
  void TearDown() override { fs::remove_all(logdir_); }
  fs::path logdir_;
};

TEST_F(DivergenceTest, TheStateFromBeforeTheBreakingStepIsSavedAndResumes) {
  std::vector<torch::Tensor> initial;
  int64_t frames_at_stop = 0;
  {
    DriverRun run(400, logdir_, "dreamerv3", kHugeRates);
    initial = weights_of(*run.agent);  // nothing has trained yet: the state before gradient step 1
    ASSERT_TRUE(all_finite(initial));
    ASSERT_EQ(run.driver->run(), kDivergedExitCode);
    // The first update broke the model (its weights are no longer finite, or no longer usable).
    frames_at_stop = run.driver->frames();
    EXPECT_EQ(frames_at_stop, 100);  // after the prefill of 50 policy steps, at the first training
  }
  ASSERT_TRUE(fs::exists(logdir_ / "checkpoint.pt"));
  DriverRun loaded(400, logdir_);
  const nlohmann::json meta =
      load_checkpoint((logdir_ / "checkpoint.pt").string(), checkpoint_parts(*loaded.agent), torch::kCPU);
  EXPECT_EQ(meta.at("gradient_steps").get<int64_t>(), 0);
  EXPECT_EQ(meta.at("behavior_updates").get<int64_t>(), 0);
  EXPECT_EQ(meta.at("frames").get<int64_t>(), frames_at_stop);
  const std::vector<torch::Tensor> saved = weights_of(*loaded.agent);
  ASSERT_EQ(saved.size(), initial.size());
  for (size_t i = 0; i < saved.size(); ++i) EXPECT_TRUE(torch::equal(saved[i], initial[i])) << "tensor " << i;
  // The optimisers are those of before the step too: no Adam state yet.
  for (const auto& o : loaded.agent->checkpoint_optimizers()) EXPECT_TRUE(o.second->state().empty()) << o.first;

  // Resumed with the preset's rates (the saved optimisers carried 1e30): it trains to the end.
  DriverRun resumed(400, logdir_);
  ASSERT_EQ(resumed.driver->run(), 0);
  EXPECT_TRUE(resumed.driver->resumed());
  EXPECT_EQ(resumed.driver->frames(), 400);
  EXPECT_GT(resumed.driver->counters().gradient_steps, 100);
  EXPECT_EQ(resumed.agent->world_model().optimizer().param_groups()[0].options().get_lr(),
            resumed.config.get<double>("model.lr"));
  EXPECT_TRUE(all_finite(weights_of(*resumed.agent)));
}

}  // namespace
}  // namespace hrssm::train
