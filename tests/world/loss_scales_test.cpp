// The world-model loss is one map of scales over named terms: model_loss = sum of scale * term.
#include <gtest/gtest.h>
#include <torch/torch.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "common/error.h"
#include "hrssm_test_support.h"

namespace hrssm::world {
namespace {

// Scales away from 0 and 1, a different one per term, so a dropped or swapped scale shows.
const LossScales kOddScales = {{"dyn", 0.3}, {"rep", 2.5},  {"image", 0.7}, {"reward", 1.5},
                               {"cont", 0.4}, {"mbr", 2.5}, {"simsr", 0.3}};

Step loss_of(const WorldModelOptions& o) {
  torch::manual_seed(0);
  WorldModel model(o);
  torch::manual_seed(99);
  return model.compute_loss(preprocess(testing::tiny_batch(), torch::kCPU));
}

std::vector<std::string> names_of(const Step& s) {
  std::vector<std::string> names;
  for (const LossTerm& t : s.terms) names.push_back(t.name);
  return names;
}

void expect_scaled_sum(const std::string& agent, const std::vector<std::string>& terms) {
  WorldModelOptions o = testing::tiny_options(agent);
  o.loss_scales = kOddScales;
  const Step s = loss_of(o);
  ASSERT_EQ(names_of(s), terms) << agent;
  double scaled = 0.0, unscaled = 0.0;
  for (const std::string& name : terms) {
    scaled += kOddScales.at(name) * s.loss(name).item<double>();
    unscaled += s.loss(name).item<double>();
  }
  const double total = s.model_loss.item<double>();
  EXPECT_NEAR(total, scaled, 1e-5 * std::abs(scaled)) << agent;
  ASSERT_GT(std::abs(unscaled - scaled), 1e-2) << agent;  // the check above would see a dropped scale
  EXPECT_EQ(s.metrics.at("dyn_loss").item<float>(), s.loss("dyn").item<float>());
  EXPECT_EQ(s.metrics.at("rep_loss").item<float>(), s.loss("rep").item<float>());

  // The scales weigh the terms and change nothing else: unit scales give the same terms.
  o.loss_scales = testing::tiny_options(agent).loss_scales;
  for (auto& entry : o.loss_scales) entry.second = 1.0;
  const Step unit = loss_of(o);
  ASSERT_EQ(names_of(unit), terms) << agent;
  for (const std::string& name : terms) EXPECT_EQ(unit.loss(name).item<float>(), s.loss(name).item<float>()) << name;
  EXPECT_NEAR(unit.model_loss.item<double>(), unscaled, 1e-5 * std::abs(unscaled)) << agent;
}

TEST(LossScales, ModelLossIsTheScaledSumOfTheHrssmTerms) {
  expect_scaled_sum("hrssm", {"dyn", "rep", "reward", "cont", "mbr", "simsr"});
}

TEST(LossScales, ModelLossIsTheScaledSumOfTheDreamerTerms) {
  expect_scaled_sum("dreamerv3", {"dyn", "rep", "image", "reward", "cont"});
}

// The KL's scales weigh its two terms' gradients: d model_loss / d prior logits at dyn 0.3,
// rep 2.5 is 0.3 d dyn + 2.5 d rep (rep is detached from the prior, so only dyn reaches it).
TEST(LossScales, KlScalesWeighTheGradientOfEachTerm) {
  WorldModelOptions o = testing::tiny_options("dreamerv3-nodecoder");
  o.loss_scales = kOddScales;
  const Step s = loss_of(o);
  const auto total = torch::autograd::grad({s.model_loss}, {s.prior.logit}, {}, true, false, true)[0];
  const auto dyn = torch::autograd::grad({s.loss("dyn")}, {s.prior.logit}, {}, true, false, true)[0];
  ASSERT_GT(dyn.abs().max().item<float>(), 0.0f);
  EXPECT_TRUE(total.allclose(0.3 * dyn, 1e-5, 1e-8));
}

TEST(LossScales, ScaleNamesMustBeTheTermNames) {
  WorldModelOptions o = testing::tiny_options();
  o.loss_scales.erase("rep");
  EXPECT_THROW(WorldModel{o}, UsageError);
  o = testing::tiny_options();
  o.loss_scales["kl"] = 1.0;
  try {
    WorldModel m(o);
    FAIL();
  } catch (const UsageError& e) {
    EXPECT_NE(std::string(e.what()).find("kl"), std::string::npos) << e.what();
  }
}

TEST(LossScales, ReadFromTheConfigBlock) {
  const LossScales scales = read_loss_scales(Config::load({}, {"loss_scales.rep=2.5", "loss_scales.mbr=0.3"}));
  std::vector<std::string> names;
  for (const auto& entry : scales) names.push_back(entry.first);
  std::vector<std::string> want = loss_term_names();
  std::sort(want.begin(), want.end());
  EXPECT_EQ(names, want);
  EXPECT_EQ(scales.at("rep"), 2.5);
  EXPECT_EQ(scales.at("mbr"), 0.3);
  EXPECT_EQ(scales.at("dyn"), config_default<double>("loss_scales.dyn"));
}

}  // namespace
}  // namespace hrssm::world
