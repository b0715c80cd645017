#include "common/fields.h"

#include <gtest/gtest.h>

#include <stdexcept>
#include <string>
#include <vector>

#include "common/error.h"

namespace hrssm {
namespace {

// One field of every supported type, in block "toy", plus the top-level `seed`.
struct Toy {
  int precision{};
  int64_t units{};
  double lr{};
  bool slow{};
  std::string name;
  std::vector<std::string> heads;
  int64_t seed{};
  int64_t not_a_key = 7;  // not visited: reading leaves it alone
};

void visit(fields::Visitor& v, Toy& o) {
  v.block("toy");
  HRSSM_FIELD(v, o, precision);
  HRSSM_FIELD(v, o, units);
  HRSSM_FIELD(v, o, lr);
  HRSSM_FIELD(v, o, slow);
  HRSSM_FIELD(v, o, name);
  HRSSM_FIELD(v, o, heads);
  v.block("");
  HRSSM_FIELD(v, o, seed);
}

const std::string kToyYaml =
    "defaults:\n"
    "  seed: 3\n"
    "  toy:\n"
    "    precision: 16\n"
    "    units: 1e3\n"
    "    lr: 3e-4\n"
    "    slow: true\n"
    "    name: walker\n"
    "    heads: [decoder, reward]\n";

Config toy_config(const std::string& extra_toy_lines = "", const std::vector<std::string>& overrides = {}) {
  return Config::load_from_text(kToyYaml + extra_toy_lines, {}, overrides);
}

TEST(Fields, ReadsEveryTypeFromItsBlock) {
  const Toy t = fields::read<Toy>(toy_config());
  EXPECT_EQ(t.precision, 16);
  EXPECT_EQ(t.units, 1000);  // an integral float converts, as Config::get does
  EXPECT_DOUBLE_EQ(t.lr, 3e-4);
  EXPECT_TRUE(t.slow);
  EXPECT_EQ(t.name, "walker");
  EXPECT_EQ(t.heads, (std::vector<std::string>{"decoder", "reward"}));
  EXPECT_EQ(t.seed, 3);
  EXPECT_EQ(t.not_a_key, 7);
}

TEST(Fields, ReadsOverrides) {
  const Toy t = fields::read<Toy>(toy_config("", {"toy.units=64", "toy.slow=false", "toy.heads=[reward]", "seed=9"}));
  EXPECT_EQ(t.units, 64);
  EXPECT_FALSE(t.slow);
  EXPECT_EQ(t.heads, (std::vector<std::string>{"reward"}));
  EXPECT_EQ(t.seed, 9);
}

TEST(Fields, AKeyWithoutAFieldIsReportedAsBlockDotKey) {
  try {
    fields::read<Toy>(toy_config("    colour: red\n"));
    FAIL() << "the key without a field was not reported";
  } catch (const std::logic_error& e) {
    EXPECT_NE(std::string(e.what()).find("toy.colour"), std::string::npos) << e.what();
  }
}

TEST(Fields, AFieldWithoutAKeyIsAUsageError) {
  const Config c = Config::load_from_text("defaults:\n  seed: 3\n  toy:\n    units: 4\n", {}, {});
  EXPECT_THROW(fields::read<Toy>(c), UsageError);
}

TEST(Fields, AValueOfTheWrongTypeIsAUsageError) {
  // The YAML's types are the defaults' types: a field must be able to hold its key's value.
  const std::string head = "defaults:\n  seed: 3\n  toy:\n    precision: 16\n    lr: 1.0\n    name: a\n    heads: []\n";
  EXPECT_THROW(fields::read<Toy>(Config::load_from_text(head + "    units: 2.5\n    slow: true\n", {}, {})), UsageError);
  EXPECT_THROW(fields::read<Toy>(Config::load_from_text(head + "    units: 2\n    slow: maybe\n", {}, {})), UsageError);
}

TEST(Fields, ValuesNameBlockDotKeyInVisitOrder) {
  Toy t;
  t.units = 5;
  t.heads = {"a", "b"};
  const auto pairs = fields::values(t);
  std::vector<std::string> keys;
  for (const auto& p : pairs) keys.push_back(p.first);
  EXPECT_EQ(keys, (std::vector<std::string>{"toy.precision", "toy.units", "toy.lr", "toy.slow", "toy.name",
                                            "toy.heads", "seed"}));
  EXPECT_EQ(pairs[1].second, ConfigValue::of_int(5));
  ASSERT_EQ(pairs[5].second.list.size(), 2u);
  EXPECT_EQ(pairs[5].second.list[1].string_value, "b");
}

TEST(Fields, WriteThenReadRoundTrips) {
  Toy t;
  t.precision = 32;
  t.units = 123;
  t.lr = 0.1 + 0.2;  // not exactly 0.3: the double survives unrounded
  t.slow = false;
  t.name = "cartpole swingup";
  t.heads = {"cont"};
  t.seed = 42;
  Config c = toy_config();
  fields::write(t, c);
  const Toy back = fields::read<Toy>(c);
  EXPECT_EQ(fields::values(back), fields::values(t));
  EXPECT_EQ(back.lr, 0.1 + 0.2);
}

TEST(Fields, WriteChecksKeysAndTypes) {
  Toy t;
  Config no_toy = Config::load_from_text("defaults:\n  seed: 3\n", {}, {});
  EXPECT_THROW(fields::write(t, no_toy), UsageError);
}

// A struct over embedded keys: load_defaults reads configs/configs.yaml, part of a block allowed.
struct RssmWidth {
  int64_t deter{};
  RssmWidth();
};
void visit(fields::Visitor& v, RssmWidth& o) {
  v.block("rssm");
  HRSSM_FIELD(v, o, deter);
}
RssmWidth::RssmWidth() { fields::load_defaults(*this); }

TEST(Fields, LoadDefaultsTakesTheEmbeddedValue) {
  EXPECT_EQ(RssmWidth().deter, config_defaults().get<int64_t>("rssm.deter"));
  EXPECT_GT(RssmWidth().deter, 0);
  // read() of the same struct checks the whole block: the other rssm keys have no field.
  EXPECT_THROW(fields::read<RssmWidth>(Config::load()), std::logic_error);
}

}  // namespace
}  // namespace hrssm
