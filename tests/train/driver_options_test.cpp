// The run, replay and dist blocks (and logdir, seed, batch_size, batch_length,
// env.action_repeat) reach DriverOptions through one field table (common/fields.h): keys,
// defaults, presets, overrides, frame counts and writing back.
#include <gtest/gtest.h>

#include <set>
#include <string>

#include "common/error.h"
#include "common/fields.h"
#include "train/driver.h"

namespace hrssm::train {
namespace {

std::set<std::string> field_keys(const DriverOptions& o) {
  std::set<std::string> keys;
  for (const auto& pair : fields::values(o)) EXPECT_TRUE(keys.insert(pair.first).second) << pair.first << " twice";
  return keys;
}

// Each field's value, converted to its key's type, equals that key's value in `config`.
void expect_fields_equal_config(const DriverOptions& o, const Config& config) {
  for (const auto& [key, value] : fields::values(o)) {
    const ConfigValue& want = config.value(key);
    EXPECT_EQ(value.convert_to(want, key), want) << key << " = " << value.to_yaml() << ", config " << want.to_yaml();
  }
}

Config with_logdir(std::vector<std::string> overrides, const std::vector<std::string>& presets = {}) {
  overrides.push_back("logdir=run");
  return Config::load(presets, overrides);
}

TEST(DriverOptions, TheFieldTableNamesEveryKeyOfItsBlocksOnce) {
  std::set<std::string> want = {"logdir", "seed", "batch_size", "batch_length", "env.action_repeat"};
  for (const char* block : {"run", "replay", "dist"})
    for (const std::string& key : config_defaults().block_keys(block)) want.insert(key);
  EXPECT_EQ(field_keys(DriverOptions()), want);
}

TEST(DriverOptions, DefaultConstructedOptionsHoldTheEmbeddedDefaults) {
  const DriverOptions o;
  expect_fields_equal_config(o, config_defaults());
  EXPECT_EQ(o.steps, 1000000);  // configs.yaml's `steps: 1e6`, a float key, in whole frames
  EXPECT_EQ(o.prefill, 2500);
  EXPECT_DOUBLE_EQ(o.train_ratio, 512.0);
  EXPECT_EQ(o.replay.capacity, 1000000);
  EXPECT_EQ(o.bucket_mb, 25);
  EXPECT_EQ(o.bucket_bytes(), int64_t{25} << 20);
  EXPECT_TRUE(o.keep_checkpoints.empty());
  EXPECT_TRUE(o.progress);  // not settings: their own defaults
  EXPECT_EQ(o.rank, 0);
}

TEST(DriverOptions, PresetsAndOverridesReachTheirFields) {
  const Config c = with_logdir({"seed=7", "env.action_repeat=4", "run.keep_checkpoints=[100, 250]",
                                "replay.on_disk=true", "dist.timeout=12.5", "run.video_pred_every=0"},
                               {"debug"});
  const DriverOptions o = DriverOptions::from_config(c);
  expect_fields_equal_config(o, c);
  EXPECT_EQ(o.logdir, "run");
  EXPECT_EQ(o.seed, 7u);
  EXPECT_EQ(o.action_repeat, 4);
  EXPECT_EQ(o.batch_size, 2);  // debug preset
  EXPECT_EQ(o.batch_length, 8);
  EXPECT_EQ(o.steps, 400);
  EXPECT_EQ(o.envs, 1);
  EXPECT_EQ(o.eval_every, 200);
  EXPECT_EQ(o.replay.capacity, 10000);  // replay.size 1e4
  EXPECT_EQ(o.replay.chunk_steps, 64);
  EXPECT_TRUE(o.replay.on_disk);
  EXPECT_EQ(o.keep_checkpoints, (std::vector<double>{100, 250}));
  EXPECT_DOUBLE_EQ(o.timeout_seconds, 12.5);
  EXPECT_EQ(o.video_pred_every, 0);
  // batch 2 x 8 at train ratio 16: one gradient step per policy step.
  EXPECT_DOUBLE_EQ(o.train_every(), 1.0);
}

TEST(DriverOptions, FrameCountsAreCutToWholeFrames) {
  const DriverOptions o = DriverOptions::from_config(with_logdir({"run.steps=1000.75", "run.log_every=2.5e3"}));
  EXPECT_EQ(o.steps, 1000);
  EXPECT_EQ(o.log_every, 2500);
}

TEST(DriverOptions, WrittenOptionsReadBackEqual) {
  DriverOptions o = DriverOptions::from_config(with_logdir({}));
  o.steps = 12345;
  o.keep_checkpoints = {500, 1500};
  o.replay.seed = 9;
  o.backend = "gloo";
  o.bucket_mb = 3;
  Config c = Config::load();
  fields::write(o, c);
  const DriverOptions back = DriverOptions::from_config(c);
  EXPECT_EQ(fields::values(back), fields::values(o));
  EXPECT_EQ(back.steps, 12345);
  EXPECT_EQ(back.keep_checkpoints, (std::vector<double>{500, 1500}));
  EXPECT_EQ(back.bucket_bytes(), int64_t{3} << 20);
}

// The exact messages: the CLI tests and users read them.
TEST(DriverOptions, ValuesOutOfRangeAreUsageErrorsNamingTheKey) {
  const std::vector<std::pair<std::vector<std::string>, std::string>> cases = {
      {{"run.steps=-5"}, "config run.steps must be >= 0, got -5.000000"},
      {{"replay.size=-1"}, "config replay.size must be >= 1, got -1"},
      {{"replay.size=0"}, "config replay.size must be >= 1, got 0"},
      {{"run.envs=0"}, "config run.envs must be >= 1"},
      {{"dist.world_size=0"}, "config dist.world_size must be >= 1, got 0"},
      {{"dist.backend=mpi"}, "config dist.backend must be auto, gloo or nccl, got 'mpi'"},
      {{"dist.bucket_mb=0"}, "config dist.bucket_mb must be >= 1"},
      {{"run.train_ratio=0"}, "config run.train_ratio must be > 0"},
      {{"replay.chunk=0"}, "config replay.chunk must be >= 1"},
      {{"run.max_nonfinite_steps=0"}, "config run.max_nonfinite_steps must be >= 1"},
      {{"batch_size=3", "dist.world_size=2"},
       "config batch_size 3 is the global batch and must divide by dist.world_size 2 (each rank samples batch_size "
       "/ world_size)"},
  };
  for (const auto& [overrides, message] : cases) {
    SCOPED_TRACE(message);
    try {
      DriverOptions::from_config(with_logdir(overrides));
      ADD_FAILURE() << "accepted";
    } catch (const UsageError& e) {
      EXPECT_EQ(std::string(e.what()), message);
    }
  }
  EXPECT_THROW(DriverOptions::from_config(Config::load()), UsageError);  // logdir empty
}

}  // namespace
}  // namespace hrssm::train
