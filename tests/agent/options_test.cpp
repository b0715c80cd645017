// The actor, critic and behavior blocks reach the actor-critic's options through one field table
// each (common/fields.h): keys, defaults, presets, overrides and writing back.
#include "agent/options.h"

#include <gtest/gtest.h>

#include <set>
#include <string>

#include "common/error.h"
#include "common/fields.h"

namespace hrssm::agent {
namespace {

std::set<std::string> keys_of_blocks(const std::set<std::string>& blocks) {
  std::set<std::string> keys;
  for (const std::string& block : blocks)
    for (const std::string& key : config_defaults().block_keys(block)) keys.insert(key);
  return keys;
}

// Each field's value, converted to its key's type, equals that key's value in `config`.
void expect_fields_equal_config(const std::vector<std::pair<std::string, ConfigValue>>& fields, const Config& config) {
  for (const auto& [key, value] : fields) {
    const ConfigValue& want = config.value(key);
    EXPECT_EQ(value.convert_to(want, key), want) << key << " = " << value.to_yaml() << ", config " << want.to_yaml();
  }
}

TEST(AgentOptions, TheFieldTablesNameEveryKeyOfTheirBlocksOnce) {
  const auto pairs = fields::values(ActorCriticOptions());
  std::set<std::string> keys;
  for (const auto& pair : pairs) EXPECT_TRUE(keys.insert(pair.first).second) << pair.first << " twice";
  EXPECT_EQ(keys, keys_of_blocks({"actor", "critic", "behavior"}));
}

TEST(AgentOptions, DefaultConstructedOptionsHoldTheEmbeddedDefaults) {
  expect_fields_equal_config(fields::values(ActorCriticOptions()), config_defaults());
  const ActorOptions actor;
  EXPECT_EQ(actor.units, 512);  // docs/spec.md §1.1: the paper's MLP width
  EXPECT_DOUBLE_EQ(actor.lr, 3e-5);
  EXPECT_DOUBLE_EQ(CriticOptions().slow_target_fraction, 0.02);
  EXPECT_EQ(BehaviorSettings().horizon, 15);
}

TEST(AgentOptions, PresetsAndOverridesReachTheirFields) {
  const Config c = Config::load({"small"}, {"critic.slow_target=false", "behavior.return_normalization=false",
                                            "actor.grad_clip=7", "behavior.horizon=9", "critic.slow_target_update=3"});
  const ActorCriticOptions o = actor_critic_options(c, 40, 3, torch::kCPU);
  expect_fields_equal_config(fields::values(o), c);
  EXPECT_EQ(o.actor.units, 128);         // small preset
  EXPECT_DOUBLE_EQ(o.critic.lr, 1e-3);   // small preset
  EXPECT_DOUBLE_EQ(o.behavior.discount, 0.99);
  EXPECT_FALSE(o.critic.slow_target);
  EXPECT_FALSE(o.behavior.return_normalization);
  EXPECT_DOUBLE_EQ(o.actor.grad_clip, 7.0);
  EXPECT_EQ(o.behavior.horizon, 9);
  EXPECT_EQ(o.critic.slow_target_update, 3);
  // The sizes come from the world model, not the config.
  EXPECT_EQ(o.actor.feat_dim, 40);
  EXPECT_EQ(o.actor.action_dim, 3);
  EXPECT_EQ(o.critic.head().in, 40);
  EXPECT_EQ(o.critic.head().units, 128);
  EXPECT_EQ(o.critic.head().layers, 2);
}

TEST(AgentOptions, WrittenOptionsReadBackEqual) {
  ActorCriticOptions o = actor_critic_options(Config::load(), 8, 2, torch::kCPU);
  o.actor.min_std = 0.25;
  o.critic.units = 33;
  o.behavior.imag_sample = false;
  o.behavior.eval_noise = 0.125;
  Config c = Config::load();
  fields::write(o, c);
  const ActorCriticOptions back = actor_critic_options(c, 8, 2, torch::kCPU);
  EXPECT_EQ(fields::values(back), fields::values(o));
  EXPECT_EQ(back.critic.units, 33);
  EXPECT_FALSE(back.behavior.imag_sample);
}

TEST(AgentOptions, ValuesOutOfRangeAreUsageErrors) {
  for (const char* bad : {"behavior.horizon=1", "critic.slow_target_update=0", "behavior.expl_amount=-0.5"}) {
    SCOPED_TRACE(bad);
    EXPECT_THROW(actor_critic_options(Config::load({}, {bad}), 8, 2, torch::kCPU), UsageError);
  }
  EXPECT_THROW(behavior_settings(Config::load({}, {"behavior.eval_noise=-1"})), UsageError);
}

}  // namespace
}  // namespace hrssm::agent
