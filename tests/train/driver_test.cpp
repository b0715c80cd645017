// A `debug` training run end to end in a temp logdir, then the same run with more steps resumes.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <torch/torch.h>

#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "agent/agent.h"
#include "support/driver_run.h"
#include "common/config.h"
#include "train/driver.h"
#include "world/world_model.h"

namespace hrssm::train {
namespace {

namespace fs = std::filesystem;

std::vector<nlohmann::json> read_rows(const fs::path& path) {
  std::vector<nlohmann::json> rows;
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line))
    if (!line.empty()) rows.push_back(nlohmann::json::parse(line));
  return rows;
}

class DriverTest : public ::testing::Test {
 protected:
  void SetUp() override {
    logdir_ = fs::temp_directory_path() / ("hrssm_driver_test_" + std::to_string(::getpid()));
    fs::remove_all(logdir_);
  }
  void TearDown() override { fs::remove_all(logdir_); }
  fs::path logdir_;
};

TEST_F(DriverTest, DebugRunEndToEndThenResume) {
  // debug: 1 env, action_repeat 2, prefill 50 policy steps, pretrain 2, one gradient step per
  // policy step (2 x 8 batch at train_ratio 16), episodes of 50 policy steps, eval every 200 frames.
  int64_t replay_size = 0;
  {
    DriverRun run(400, logdir_);
    ASSERT_EQ(run.driver->run(), 0);
    const DriverCounters& c = run.driver->counters();
    EXPECT_EQ(c.policy_steps, 200);
    EXPECT_EQ(run.driver->frames(), 400);
    // Training calls at policy steps 50..199: pretrain 2 at the first, then 1 each.
    EXPECT_EQ(c.gradient_steps, 2 + 149);
    EXPECT_EQ(c.train_episodes, 4);
    EXPECT_EQ(c.evaluations, 3);  // after the prefill (100 frames), at 200 and at 400 frames
    // 4 episodes of 51 entries (reset + 50 steps) plus the next episode's reset entry.
    replay_size = run.driver->replay().size();
    EXPECT_EQ(replay_size, 4 * 51 + 1);
    EXPECT_EQ(run.agent->behavior_updates(), c.gradient_steps);
  }
  ASSERT_TRUE(fs::exists(logdir_ / "checkpoint.pt"));
  ASSERT_TRUE(fs::exists(logdir_ / "config.yaml"));
  Config expected = debug_config(400);
  expected.set("logdir", logdir_.string());
  EXPECT_EQ(Config::from_yaml_file((logdir_ / "config.yaml").string()), expected);
  const auto rows = read_rows(logdir_ / "metrics.jsonl");
  ASSERT_FALSE(rows.empty());
  int eval_rows = 0, train_rows = 0;
  int64_t last_step = -1;
  for (const auto& r : rows) {
    ASSERT_TRUE(r.contains("step"));
    EXPECT_GE(r["step"].get<int64_t>(), last_step);
    last_step = r["step"].get<int64_t>();
    if (r.contains("eval_return")) {
      ++eval_rows;
      EXPECT_GE(r["eval_return"].get<double>(), 0.0);
      EXPECT_LE(r["eval_return"].get<double>(), 50.0);  // cartpole rewards are in [0, 1] per frame
    }
    if (r.contains("model_loss")) {
      ++train_rows;
      for (const char* k : {"actor_loss", "value_loss", "kl", "actor_entropy", "ema_005", "ema_095", "gradient_steps"})
        EXPECT_TRUE(r.contains(k)) << k;
    }
  }
  EXPECT_EQ(eval_rows, 3);
  EXPECT_GE(train_rows, 2);
  EXPECT_TRUE(std::any_of(rows.begin(), rows.end(), [](const auto& r) { return r.contains("train_return"); }));
  EXPECT_TRUE(std::any_of(rows.begin(), rows.end(), [](const auto& r) { return r.contains("fps"); }));

  {
    // The same command with more steps: loads the checkpoint and continues the counters.
    DriverRun run(600, logdir_);
    ASSERT_TRUE(run.driver->load_checkpoint());
    EXPECT_EQ(run.driver->counters().policy_steps, 200);
    EXPECT_EQ(run.driver->counters().gradient_steps, 151);
    EXPECT_EQ(run.driver->replay().size(), replay_size);
    EXPECT_EQ(run.agent->behavior_updates(), 151);
  }
  {
    DriverRun run(600, logdir_);
    ASSERT_EQ(run.driver->run(), 0);
    EXPECT_TRUE(run.driver->resumed());
    EXPECT_EQ(run.driver->counters().policy_steps, 300);
    EXPECT_EQ(run.driver->counters().gradient_steps, 151 + 100);
    EXPECT_EQ(run.driver->counters().resumes, 1);
    // The old data stayed: 4 full episodes + the interrupted one's reset entry, then 2 more episodes.
    EXPECT_GE(run.driver->replay().size(), replay_size + 100);
  }
  const auto rows2 = read_rows(logdir_ / "metrics.jsonl");
  EXPECT_GT(rows2.size(), rows.size());
  EXPECT_EQ(rows2.back()["step"].get<int64_t>(), 600);
}


TEST_F(DriverTest, HrssmCheckpointRestoresTheMaskStream) {
  // The cube masks come from a host Rng, not torch's generator: a resumed run must continue that
  // stream, or it would replay the masks of the run's start.
  Rng::State saved;
  {
    DriverRun run(200, logdir_, "hrssm");
    ASSERT_EQ(run.driver->run(), 0);
    ASSERT_NE(run.agent->world_model().host_rng(), nullptr);
    ASSERT_GT(run.driver->counters().gradient_steps, 0);
    saved = run.agent->world_model().host_rng()->state();
  }
  DriverRun fresh(400, logdir_, "hrssm");
  Rng* mask_rng = fresh.agent->world_model().host_rng();
  ASSERT_NE(mask_rng, nullptr);
  EXPECT_FALSE(mask_rng->state() == saved);  // the run drew masks, a fresh model has not
  ASSERT_TRUE(fresh.driver->load_checkpoint());
  EXPECT_TRUE(mask_rng->state() == saved);
  // The restored stream continues: the next mask equals the one the first run would have drawn.
  Rng continued(0);
  continued.set_state(saved);
  auto& masks = *fresh.agent->world_model().mask_generator();
  const torch::Tensor next = masks.patterns(1);
  EXPECT_TRUE(mask_rng->state() == [&] {
    for (int i = 15; i > 0; --i) continued.randint(static_cast<uint64_t>(i) + 1);  // one 4x4 shuffle
    return continued.state();
  }());
  EXPECT_DOUBLE_EQ(next.sum().item<double>(), 8.0);  // 50% of 16 patches
}

}  // namespace
}  // namespace hrssm::train
