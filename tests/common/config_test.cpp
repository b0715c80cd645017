#include "common/config.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <set>
#include <stdexcept>
#include <fstream>
#include <sstream>

#include "common/error.h"
#include "common/configs_embedded.h"

namespace hrssm {
namespace {

const char* kPresets = R"(
defaults:
  seed: 0
  steps: 1e6
  batch_size: 16
  model_lr: 1e-4
  reward_EMA: true
  task: dmc_walker_walk
  size: [64, 64]
  grad_heads: [reward, cont]
  augmentation: []
  logdir: ""
a:
  batch_size: 8
  task: dmc_cartpole_swingup
b:
  batch_size: 4
  seed: 7
empty: {}
bad_key:
  batch_sise: 3
bad_type:
  batch_size: 0.5
)";

std::string message_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const UsageError& e) {
    return e.what();
  }
  return "(no UsageError)";
}

TEST(Config, PresetsMergeLeftToRightThenOverrides) {
  EXPECT_EQ(Config::load_from_text(kPresets, {}, {}).get<int>("batch_size"), 16);
  EXPECT_EQ(Config::load_from_text(kPresets, {"a", "b"}, {}).get<int>("batch_size"), 4);
  EXPECT_EQ(Config::load_from_text(kPresets, {"b", "a"}, {}).get<int>("batch_size"), 8);
  const Config c = Config::load_from_text(kPresets, {"a", "b"}, {"batch_size=2", "seed=9"});
  EXPECT_EQ(c.get<int>("batch_size"), 2);
  EXPECT_EQ(c.get<int>("seed"), 9);
  EXPECT_EQ(c.get<std::string>("task"), "dmc_cartpole_swingup");  // from a, untouched by b
  EXPECT_EQ(Config::load_from_text(kPresets, {"empty"}, {}), Config::load_from_text(kPresets, {}, {}));
}

TEST(Config, NumbersInScientificNotation) {
  const Config c = Config::load_from_text(kPresets, {}, {});
  EXPECT_EQ(c.value("steps").kind, ConfigValue::Kind::Float);
  EXPECT_EQ(c.get<int64_t>("steps"), 1000000);
  EXPECT_EQ(c.get<int>("steps"), 1000000);
  EXPECT_DOUBLE_EQ(c.get<double>("model_lr"), 1e-4);
  EXPECT_DOUBLE_EQ(c.get<double>("batch_size"), 16.0);  // ints read as numbers too
}

TEST(Config, OverrideParsingPerType) {
  Config c = Config::load_from_text(kPresets, {}, {});
  c.apply_override("batch_size=1e3");  // integral float into an int key
  EXPECT_EQ(c.value("batch_size").kind, ConfigValue::Kind::Int);
  EXPECT_EQ(c.get<int>("batch_size"), 1000);
  c.apply_override("model_lr=3");  // int into a float key stays a float
  EXPECT_EQ(c.value("model_lr").kind, ConfigValue::Kind::Float);
  EXPECT_DOUBLE_EQ(c.get<double>("model_lr"), 3.0);
  c.apply_override("reward_EMA=False");
  EXPECT_FALSE(c.get<bool>("reward_EMA"));
  c.apply_override("size=[32, 48]");
  EXPECT_EQ(c.get<std::vector<int>>("size"), (std::vector<int>{32, 48}));
  c.apply_override("task=123");  // a string key keeps the text
  EXPECT_EQ(c.get<std::string>("task"), "123");
  c.apply_override("logdir=runs/a=b");  // only the first '=' splits
  EXPECT_EQ(c.get<std::string>("logdir"), "runs/a=b");
  c.apply_override("augmentation=[crop, shift]");  // empty default list takes any scalars
  EXPECT_EQ(c.get<std::vector<std::string>>("augmentation"), (std::vector<std::string>{"crop", "shift"}));
  c.set("seed", 5);
  EXPECT_EQ(c.get<int>("seed"), 5);
  c.set("task", "dmc_cheetah_run");
  EXPECT_EQ(c.get<std::string>("task"), "dmc_cheetah_run");
}

TEST(Config, UnknownKeyErrorSuggestsClosest) {
  EXPECT_EQ(message_of([] { Config::load_from_text(kPresets, {}, {"modl_lr=1"}); }),
            "unknown config key 'modl_lr'; did you mean 'model_lr'?");
  EXPECT_EQ(message_of([] { Config::load_from_text(kPresets, {}, {"zzzzzzzz=1"}); }),
            "unknown config key 'zzzzzzzz'");
  const std::string preset_error = message_of([] { Config::load_from_text(kPresets, {"bad_key"}, {}); });
  EXPECT_NE(preset_error.find("unknown config key 'batch_sise'; did you mean 'batch_size'?"), std::string::npos);
  EXPECT_NE(preset_error.find("bad_key"), std::string::npos);
  EXPECT_EQ(message_of([] { Config::load_from_text(kPresets, {"smal"}, {}); }),
            "unknown config preset 'smal'");
  EXPECT_EQ(message_of([] { Config::load_from_text(kPresets, {"emtpy"}, {}); }),
            "unknown config preset 'emtpy'; did you mean 'empty'?");
  const Config c = Config::load_from_text(kPresets, {}, {});
  EXPECT_EQ(message_of([&] { c.get<int>("sed"); }), "unknown config key 'sed'; did you mean 'seed'?");
}

TEST(Config, TypeErrorsNameKeyAndValue) {
  const auto override_error = [](const std::string& o) {
    return message_of([&] { Config::load_from_text(kPresets, {}, {o}); });
  };
  EXPECT_EQ(override_error("batch_size=2.5"), "config key 'batch_size' expects an integer, got a number '2.5'");
  EXPECT_NE(override_error("batch_size=abc").find("expects an integer"), std::string::npos);
  EXPECT_NE(override_error("model_lr=fast").find("'model_lr' expects a number"), std::string::npos);
  EXPECT_NE(override_error("reward_EMA=1").find("'reward_EMA' expects a bool"), std::string::npos);
  EXPECT_NE(override_error("size=64").find("'size' expects a list"), std::string::npos);
  EXPECT_NE(override_error("size=[a, b]").find("'size' expects an integer"), std::string::npos);
  EXPECT_NE(override_error("task=[a]").find("'task' expects a string"), std::string::npos);
  EXPECT_NE(override_error("batch_size").find("key=value"), std::string::npos);
  EXPECT_NE(message_of([] { Config::load_from_text(kPresets, {"bad_type"}, {}); }).find("bad_type"),
            std::string::npos);
  const Config c = Config::load_from_text(kPresets, {}, {});
  EXPECT_NE(message_of([&] { c.get<bool>("seed"); }).find("not a bool"), std::string::npos);
  EXPECT_NE(message_of([&] { c.get<int>("model_lr"); }).find("model_lr"), std::string::npos);
  EXPECT_NE(message_of([&] { c.get<std::vector<int>>("task"); }).find("not a list"), std::string::npos);
}

TEST(Config, EmbeddedDefaultsHaveSpecValues) {
  const Config c = Config::load();
  EXPECT_EQ(c.get<int>("batch_size"), 16);
  EXPECT_EQ(c.get<int>("batch_length"), 64);
  EXPECT_EQ(c.get<int>("train_ratio"), 512);
  EXPECT_EQ(c.get<int>("dyn_deter"), 512);
  EXPECT_EQ(c.get<int>("prefill"), 2500);
  EXPECT_EQ(c.get<int64_t>("dataset_size"), 1000000);
  EXPECT_DOUBLE_EQ(c.get<double>("model_lr"), 1e-4);
  EXPECT_DOUBLE_EQ(c.get<double>("actor_lr"), 3e-5);
  EXPECT_DOUBLE_EQ(c.get<double>("discount"), 0.997);
  EXPECT_DOUBLE_EQ(c.get<double>("mask_ratio"), 0.5);
  EXPECT_DOUBLE_EQ(c.get<double>("simsr_discount"), 0.99);
  EXPECT_DOUBLE_EQ(c.get<double>("encoder_tau"), 0.05);
  EXPECT_EQ(c.get<std::vector<int>>("size"), (std::vector<int>{64, 64}));
  EXPECT_EQ(Config::load({"paper"}), c);
  const Config debug = Config::load({"debug"});
  EXPECT_EQ(debug.get<int>("dyn_deter"), 32);
  EXPECT_EQ(debug.get<int>("batch_size"), 2);
  EXPECT_EQ(debug.get<int>("steps"), 400);
  EXPECT_EQ(Config::load({"small"}).get<int>("cnn_depth"), 16);
  EXPECT_EQ(Config::load({"small"}).get<int>("encoder.depth"), 16);
  EXPECT_EQ(c.get<std::string>("agent"), "hrssm");
  EXPECT_EQ(c.get<std::string>("device"), "auto");
  EXPECT_EQ(Config::preset_names(), (std::vector<std::string>{"paper", "small", "debug", "maniskill", "maniskill_small"}));
}

TEST(Config, ResolvedConfigRoundTrips) {
  Config c = Config::load({"small"}, {"model_lr=3.3e-4", "task=a \"quoted\" name", "logdir=123",
                                      "grad_heads=[reward]", "seed=-4", "discount=0.1"});
  const std::string text = c.to_yaml();
  const Config back = Config::from_yaml_text(text);
  EXPECT_EQ(back, c);
  EXPECT_EQ(back.get<std::string>("logdir"), "123");
  EXPECT_EQ(back.to_yaml(), text);
  // Every default round-trips as well, exactly (floats use the shortest exact form).
  EXPECT_EQ(Config::from_yaml_text(Config::load().to_yaml()), Config::load());
  const auto path = std::filesystem::temp_directory_path() / "hrssm_config_test.yaml";
  c.save_yaml(path.string());
  EXPECT_EQ(Config::from_yaml_file(path.string()), c);
  EXPECT_THROW(Config::from_yaml_file("/nonexistent/hrssm.yaml"), UsageError);
  EXPECT_THROW(Config::from_yaml_text("modl_lr: 1\n"), UsageError);
}

// Minimised crasher of fuzz/fuzz_config_set (fuzz/regressions/config_set/nul_in_string): a value
// holding a control character was written raw into the quoted YAML string, and a NUL ended the
// string when it was read back, so a saved config.yaml no longer matched its run.
TEST(ConfigValue, FuzzFoundControlCharactersRoundTripThroughYaml) {
  for (const std::string& text : {std::string("\0#", 2), std::string("a\0b", 3), std::string("tab\there"),
                                 std::string("new\nline\r"), std::string("bell\x07 del\x7f")}) {
    const ConfigValue v = ConfigValue::of_string(text);
    EXPECT_EQ(ConfigValue::parse(v.to_yaml()), v) << v.to_yaml();
  }
  EXPECT_EQ(ConfigValue::parse(std::string("\0#", 2)), ConfigValue::parse(ConfigValue::parse(std::string("\0#", 2)).to_yaml()));
  Config c = Config::load();
  c.set("task", std::string("dmc\x01walker\0", 12));
  EXPECT_EQ(Config::from_yaml_text(c.to_yaml()), c);
}

// fuzz/regressions/config_yaml: a key that is a list ("[a]: 1", at the top or in a block) threw
// YAML::BadConversion out of from_yaml_text, an internal error instead of a usage error.
TEST(Config, FuzzFoundKeysThatAreNoNamesAreUsageErrors) {
  for (const char* text : {"[a]: 1\n", "rssm: {[x]: 1}\n", "{a: 1}: 2\n"}) {
    try {
      Config::from_yaml_text(text);
      ADD_FAILURE() << "accepted " << text;
    } catch (const UsageError& e) {
      EXPECT_NE(std::string(e.what()).find("must be a name"), std::string::npos) << e.what();
    }
  }
}

// fuzz/regressions/config_set/float_overflows_to_inf: "1e3003" reads as inf, which to_yaml writes
// as ".inf"; that read back as a string, so the value (and a saved config.yaml) did not round-trip.
TEST(ConfigValue, FuzzFoundInfinitiesAndNanRoundTrip) {
  for (const char* text : {"1e3003", "-1e400", ".inf", "-.Inf", ".nan"}) {
    const ConfigValue v = ConfigValue::parse(text);
    EXPECT_EQ(v.kind, ConfigValue::Kind::Float) << text;
    EXPECT_EQ(ConfigValue::parse(v.to_yaml()), v) << text;
  }
  EXPECT_EQ(ConfigValue::parse("\".inf\"").kind, ConfigValue::Kind::String);
  Config c = Config::load();
  c.set("discount", "1e400");
  EXPECT_EQ(Config::from_yaml_text(c.to_yaml()), c);
}

TEST(Config, BlocksAndAliasesNameTheSameValues) {
  Config c = Config::load();
  EXPECT_EQ(c.get<int>("rssm.deter"), 512);
  EXPECT_EQ(c.get<int>("dyn_deter"), 512);  // the reference's flat name
  EXPECT_EQ(c.resolve("dyn_discrete"), (std::vector<std::string>{"rssm.classes"}));
  EXPECT_TRUE(c.explicit_keys().empty());
  const auto set = c.apply_override("units=128");  // one alias, three keys
  EXPECT_EQ(set, (std::vector<std::string>{"heads.units", "actor.units", "critic.units"}));
  EXPECT_EQ(c.get<int>("heads.units"), 128);
  EXPECT_EQ(c.get<int>("actor.units"), 128);
  EXPECT_EQ(c.get<int>("critic.units"), 128);
  EXPECT_EQ(c.explicit_keys(), (std::set<std::string>{"heads.units", "actor.units", "critic.units"}));
  c.apply_override("rssm.deter=64");
  EXPECT_EQ(c.get<int>("dyn_deter"), 64);
  EXPECT_EQ(message_of([] { Config::load({}, {"rssm.detr=1"}); }),
            "unknown config key 'rssm.detr'; did you mean 'rssm.deter'?");
  // Presets mark what they set as explicit; `defaults` does not.
  const Config debug = Config::load({"debug"});
  EXPECT_TRUE(debug.explicit_keys().count("rssm.deter"));
  EXPECT_FALSE(debug.explicit_keys().count("rssm.unimix"));
}

TEST(Config, RetiredKeysAreUnknownToOverrides) {
  // Keys that only ever accepted one value are gone; --set on them is the usual error.
  for (const char* key : {"dyn_cell", "resource_files", "img_source", "act", "opt", "nomlr"}) {
    const std::string message = message_of([&] { Config::load({}, {std::string(key) + "=x"}); });
    EXPECT_EQ(message.rfind("unknown config key '" + std::string(key) + "'", 0), 0u) << message;
  }
}

TEST(Config, SavedYamlNestsBlocks) {
  const std::string text = Config::load({"debug"}).to_yaml();
  EXPECT_NE(text.find("\nconfig_version: 2\n"), std::string::npos) << text;
  EXPECT_NE(text.find("\nrssm:\n  deter: 32\n  hidden: 32\n"), std::string::npos) << text;
  EXPECT_NE(text.find("\ndistraction:\n  mode: none\n  source: procedural\n"), std::string::npos) << text;
  EXPECT_EQ(text.find("dyn_deter"), std::string::npos);
}

// A config.yaml as hrssm wrote it before config_version existed (flat keys, retired keys).
const char* kVersion1 = R"(# resolved hrssm configuration
logdir: runs/old
seed: 3
deterministic_run: true
steps: 400.0
eval_every: 200.0
device: cpu
threads: 2
task: dmc_cartpole_balance
size: [64, 64]
envs: 1
action_repeat: 2
distraction: video
img_source: video
resource_files: "../distractors/*.mp4"
total_frames: 500
distracting_cs_intensity: 0.2
agent: hrssm-nobisim
dyn_deter: 32
dyn_cell: gru_layer_norm
units: 32
reward_layers: 2
cont_layers: 2
kernel_size: 4
model_lr: 3e-4
ac_opt_eps: 2e-5
reward_EMA: false
nomlr: true
nosimsr: false
augmentation: []
replay_chunk: 64
)";

TEST(Config, Version1FilesMigrate) {
  const Config c = Config::from_yaml_text(kVersion1);
  EXPECT_EQ(c.get<int>("config_version"), Config::current_version());
  EXPECT_EQ(c.get<std::string>("logdir"), "runs/old");
  EXPECT_EQ(c.get<int>("seed"), 3);
  EXPECT_EQ(c.get<int>("run.steps"), 400);
  EXPECT_EQ(c.get<int>("run.eval_every"), 200);
  EXPECT_EQ(c.get<std::string>("device"), "cpu");
  EXPECT_EQ(c.get<std::string>("task"), "dmc_cartpole_balance");
  EXPECT_EQ(c.get<std::string>("distraction.mode"), "video");
  EXPECT_EQ(c.get<std::string>("distraction.source"), "procedural");  // version 1 never saved it
  EXPECT_EQ(c.get<int>("distraction.frames"), 500);
  EXPECT_DOUBLE_EQ(c.get<double>("distraction.difficulty"), 0.2);
  EXPECT_EQ(c.get<std::string>("agent"), "hrssm-nobisim");
  EXPECT_EQ(c.get<int>("rssm.deter"), 32);
  EXPECT_EQ(c.get<int>("actor.units"), 32);
  EXPECT_EQ(c.get<int>("critic.units"), 32);
  EXPECT_DOUBLE_EQ(c.get<double>("model.lr"), 3e-4);
  EXPECT_DOUBLE_EQ(c.get<double>("actor.eps"), 2e-5);
  EXPECT_DOUBLE_EQ(c.get<double>("critic.eps"), 2e-5);
  EXPECT_FALSE(c.get<bool>("behavior.return_normalization"));
  EXPECT_DOUBLE_EQ(c.get<double>("loss_scales.mbr"), 0.0);    // nomlr: true
  EXPECT_DOUBLE_EQ(c.get<double>("loss_scales.simsr"), 1.0);  // nosimsr: false
  EXPECT_EQ(c.get<int>("replay.chunk"), 64);
  EXPECT_TRUE(c.explicit_keys().empty());
  // Saved again, it is a version-2 file that reads back to the same config.
  EXPECT_EQ(Config::from_yaml_text(c.to_yaml()), c);
}

TEST(Config, NewerVersionsAndBadFilesAreRefused) {
  EXPECT_EQ(message_of([] { Config::from_yaml_text("config_version: 99\nseed: 1\n"); }),
            "config_version 99 was written by a newer hrssm (this one reads up to 2)");
  EXPECT_NE(message_of([] { Config::from_yaml_text("config_version: 2\ndyn_cell: gru\n"); }).find("unknown config key 'dyn_cell'"),
            std::string::npos);  // retired keys are dropped only from version-1 files
  EXPECT_NE(message_of([] { Config::from_yaml_text("rsm:\n  deter: 3\n"); }).find("unknown config block 'rsm'; did you mean 'rssm'?"),
            std::string::npos);
  EXPECT_NE(message_of([] { Config::from_yaml_text("[1, 2]"); }).find("expected a mapping"), std::string::npos);
}

TEST(ConfigBlock, ReadsRelativeKeysAndReportsUnreadOnes) {
  const Config c = Config::load({"debug"});
  ConfigBlock rssm(c, "rssm");
  EXPECT_EQ(rssm.get<int64_t>("deter"), 32);
  EXPECT_EQ(rssm.get<int64_t>("stoch"), 4);
  try {
    rssm.expect_all_read();
    FAIL() << "unread keys were not reported";
  } catch (const std::logic_error& e) {
    EXPECT_EQ(std::string(e.what()),
              "config block 'rssm': nothing reads rssm.hidden, rssm.classes, rssm.unimix "
              "(remove it from configs/configs.yaml or read it)");
  }
  rssm.get<int64_t>("hidden");
  rssm.get<int64_t>("classes");
  rssm.get<double>("unimix");
  EXPECT_NO_THROW(rssm.expect_all_read());
  EXPECT_THROW(ConfigBlock(c, "nosuch"), UsageError);
}

TEST(Config, EditDistance) {
  EXPECT_EQ(edit_distance("kitten", "sitting"), 3u);
  EXPECT_EQ(edit_distance("", "abc"), 3u);
  EXPECT_EQ(edit_distance("model_lr", "model_lr"), 0u);
  EXPECT_EQ(closest_name("actr_lr", {"actor_lr", "value_lr", "model_lr"}), "actor_lr");
}

TEST(Config, EmbeddedCopyMatchesConfigsYaml) {
  // The program embeds configs/configs.yaml; configs/embed.sh regenerates the embedded copy.
  const auto path = std::filesystem::path(HRSSM_SOURCE_DIR) / "configs" / "configs.yaml";
  std::ifstream in(path);
  ASSERT_TRUE(in) << path;
  std::stringstream text;
  text << in.rdbuf();
  EXPECT_TRUE(text.str() == embedded_configs_yaml()) << "run configs/embed.sh";
}

}  // namespace
}  // namespace hrssm
