// No dead keys: every block of configs/configs.yaml has a reader, and each reader checks that it
// read every key of its block (ConfigBlock::expect_all_read), for the defaults and every preset.
#include <gtest/gtest.h>

#include <set>
#include <string>

#include "agent/options.h"
#include "cli/run_setup.h"
#include "common/config.h"
#include "distract/spec.h"
#include "train/driver.h"
#include "world/world_config.h"

namespace hrssm {
namespace {

// Each block's reader, run on `c`; throws (logic_error) when a key of its block is not read.
void read_every_block(Config c) {
  c.set("logdir", "unused");
  train::DriverOptions::from_config(c);          // run, replay, dist
  cli::run_env_config(c);                        // env
  distract::distractions_from_config(c);         // distraction
  agent::actor_critic_options(c, 8, 2, torch::kCPU);  // actor, critic, behavior
  agent::behavior_settings(c);
  world::world_model_options(c, "hrssm", 2, torch::kCPU);  // encoder, rssm, heads, model, loss_scales, hrssm
}

TEST(ConfigCoverage, EveryBlockHasAReader) {
  std::set<std::string> blocks;
  const Config config = Config::load();
  for (const auto& key : config.keys()) {
    const size_t dot = key.find('.');
    if (dot != std::string::npos) blocks.insert(key.substr(0, dot));
  }
  const std::set<std::string> read = {"run",   "replay", "dist", "env",   "distraction", "actor",       "critic", "behavior",
                                      "encoder", "rssm", "heads", "model",       "loss_scales", "hrssm"};
  EXPECT_EQ(blocks, read) << "a new block needs a reader (and a line in read_every_block)";
}

TEST(ConfigCoverage, EveryKeyOfEveryBlockIsRead) {
  EXPECT_NO_THROW(read_every_block(Config::load()));
  for (const auto& preset : Config::preset_names()) {
    SCOPED_TRACE(preset);
    EXPECT_NO_THROW(read_every_block(Config::load({preset})));
  }
}

TEST(ConfigCoverage, AnUnreadKeyIsReported) {
  // A block key no reader asks for makes the reader throw, naming it.
  const std::string yaml = std::string("defaults:\n  replay:\n    size: 10\n    chunk: 4\n    seed: -1\n"
                                       "    on_disk: false\n    colour: red\n");
  const Config c = Config::load_from_text(yaml, {}, {});
  const ConfigBlock replay(c, "replay");
  replay.get<int64_t>("size");
  replay.get<int64_t>("chunk");
  replay.get<int64_t>("seed");
  replay.get<bool>("on_disk");
  try {
    replay.expect_all_read();
    FAIL() << "the unread key was not reported";
  } catch (const std::logic_error& e) {
    EXPECT_NE(std::string(e.what()).find("nothing reads replay.colour"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace hrssm
