// The world model's blocks reach WorldModelOptions through its field table (common/fields.h).
#include "world/world_config.h"

#include <gtest/gtest.h>

#include <set>
#include <string>

#include "common/fields.h"

namespace hrssm::world {
namespace {

TEST(WorldConfig, TheFieldTableNamesEveryKeyOfItsBlocksOnce) {
  std::set<std::string> keys;
  for (const auto& pair : fields::values(WorldModelOptions()))
    EXPECT_TRUE(keys.insert(pair.first).second) << pair.first << " twice";
  std::set<std::string> want = {"precision"};
  for (const char* block : {"encoder", "rssm", "heads", "model", "hrssm"})
    for (const std::string& key : config_defaults().block_keys(block)) want.insert(key);
  EXPECT_EQ(keys, want);
}

TEST(WorldConfig, RssmDefaultsAreTheEmbeddedOnes) {
  const RSSMOptions o;
  EXPECT_EQ(o.deter, config_defaults().get<int64_t>("rssm.deter"));
  EXPECT_EQ(o.classes, config_defaults().get<int64_t>("rssm.classes"));
  EXPECT_EQ(o.stoch, 32);  // docs/spec.md §1.1: 32 x 32 latents
  EXPECT_EQ(o.classes, 32);
  EXPECT_DOUBLE_EQ(o.unimix, 0.01);
  EXPECT_EQ(o.feat_dim(), 32 * 32 + 512);
}

TEST(WorldConfig, DefaultOptionsAreTheDefaultConfigsOnes) {
  const WorldModelOptions d;
  const WorldModelOptions read = world_model_options(Config::load({}), "dreamerv3", 2, torch::kCPU);
  EXPECT_EQ(fields::values(d), fields::values(read));
  EXPECT_EQ(d.loss_scales, read.loss_scales);
  EXPECT_DOUBLE_EQ(d.loss_scales.at("dyn"), 0.5);
  EXPECT_EQ(d.encoder.image_size, 64);  // env.size, though not a field of the table
  EXPECT_EQ(d.decoder.depth, d.encoder.depth);
  EXPECT_EQ(d.decoder.minres, 4);
  EXPECT_EQ(d.heads.units, 512);
  EXPECT_EQ(d.heads.layers, 2);
  EXPECT_DOUBLE_EQ(d.mask.mask_ratio, 0.5);
  EXPECT_DOUBLE_EQ(d.bisim.simsr_discount, 0.99);
  EXPECT_DOUBLE_EQ(d.bisim.simsr_reward_scale, 1.0);  // the key's -1 (the task's), unresolved
  EXPECT_DOUBLE_EQ(d.lr, 1e-4);
}

TEST(WorldConfig, PresetsAndOverridesReachTheirFields) {
  const Config c = Config::load({"small"}, {"rssm.classes=7", "hrssm.mask_ratio=0.25", "hrssm.block_size=2",
                                            "hrssm.mask_per_sequence=true", "hrssm.simsr_discount=0.9",
                                            "hrssm.simsr_skip_boundaries=true", "model.grad_heads=[reward]",
                                            "precision=16", "heads.layers=3", "encoder.minres=8"});
  const WorldModelOptions o = world_model_options(c, "hrssm", 2, torch::kCPU);
  EXPECT_EQ(o.rssm.classes, 7);
  EXPECT_EQ(o.rssm.deter, 256);  // small preset
  EXPECT_EQ(o.rssm.stoch, 16);
  EXPECT_EQ(o.rssm.action_dim, 2);
  EXPECT_EQ(o.encoder.depth, 16);
  EXPECT_EQ(o.encoder.minres, 8);
  EXPECT_EQ(o.decoder.depth, 16);  // mirrors the encoder
  EXPECT_EQ(o.encoder.image_size, 64);
  EXPECT_EQ(o.heads.units, 128);
  EXPECT_EQ(o.heads.layers, 3);
  EXPECT_DOUBLE_EQ(o.lr, 3e-4);
  EXPECT_EQ(o.grad_heads, (std::vector<std::string>{"reward"}));
  EXPECT_EQ(o.precision, "16");
  EXPECT_DOUBLE_EQ(o.mask.mask_ratio, 0.25);
  EXPECT_EQ(o.mask.block_size, 2);
  EXPECT_TRUE(o.mask.mask_per_sequence);
  EXPECT_EQ(o.mask.patch_size, 10);
  EXPECT_DOUBLE_EQ(o.bisim.simsr_discount, 0.9);
  EXPECT_TRUE(o.bisim.simsr_skip_boundaries);
  EXPECT_FALSE(o.bisim.simsr_reward_next);
  EXPECT_EQ(o.projection_dim, 32);
  EXPECT_DOUBLE_EQ(o.encoder_tau, 0.05);
  EXPECT_EQ(o.loss_scales.at("simsr"), 1.0);
}

TEST(WorldConfig, WrittenOptionsReadBackEqual) {
  WorldModelOptions o = world_model_options(Config::load({"debug"}), "hrssm", 2, torch::kCPU);
  o.rssm.unimix = 0.03;
  o.mask.mask_ratio = 0.75;
  o.bisim.simsr_reward_next = true;
  o.dynamics_tau = 0.5;
  o.bisim.simsr_reward_scale = 2.0;  // an explicit scale, not the task's (-1)
  Config c = Config::load({"debug"});
  fields::write(o, c);
  const WorldModelOptions back = world_model_options(c, "hrssm", 2, torch::kCPU);
  EXPECT_EQ(fields::values(back), fields::values(o));
  EXPECT_DOUBLE_EQ(back.mask.mask_ratio, 0.75);
  EXPECT_TRUE(back.bisim.simsr_reward_next);
}

}  // namespace
}  // namespace hrssm::world
