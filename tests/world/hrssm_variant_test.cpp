// Each --agent of the HRSSM family removes or changes exactly its own loss terms.
#include <gtest/gtest.h>
#include <torch/torch.h>

#include "common/error.h"
#include "hrssm_test_support.h"
#include "nn/bf16_product.h"
#include "world/bisim.h"
#include "world/hrssm_losses.h"

namespace hrssm::world {
namespace {

using testing::tiny_batch;
using testing::tiny_model;

struct Terms {
  float kl, reward, cont, mbr = NAN, simsr = NAN, total;
};

// The KL's two terms at the model's scales.
torch::Tensor scaled_kl(const WorldModel& model, const Step& s) {
  const LossScales& k = model.options().loss_scales;
  return k.at("dyn") * s.loss("dyn") + k.at("rep") * s.loss("rep");
}

// One loss evaluation; every model is built from the same torch seed and mask seed, so the
// terms a variant shares with `hrssm` are computed from the same weights, mask and samples.
Terms terms_of(WorldModel& model, const Batch& batch) {
  torch::manual_seed(99);
  auto s = model.compute_loss(preprocess(batch, torch::kCPU));
  Terms t;
  t.kl = scaled_kl(model, s).item<float>();
  t.reward = s.loss("reward").item<float>();
  t.cont = s.loss("cont").item<float>();
  if (s.loss("mbr").defined()) t.mbr = s.loss("mbr").item<float>();
  if (s.loss("simsr").defined()) t.simsr = s.loss("simsr").item<float>();
  t.total = s.model_loss.item<float>();
  return t;
}

float sum_of(const Terms& t) {
  return t.kl + t.reward + t.cont + (std::isnan(t.mbr) ? 0 : t.mbr) + (std::isnan(t.simsr) ? 0 : t.simsr);
}

class HrssmVariants : public ::testing::Test {
 protected:
  Batch batch = tiny_batch();
  Terms full = [this] {
    auto m = tiny_model("hrssm");
    return terms_of(*m, batch);
  }();
};

TEST_F(HrssmVariants, FullModelIsTheSumOfAllFiveTerms) {
  EXPECT_FALSE(std::isnan(full.mbr));
  EXPECT_FALSE(std::isnan(full.simsr));
  EXPECT_NEAR(full.total, sum_of(full), 1e-5);
}

TEST_F(HrssmVariants, NoBisimDropsOnlyTheSimilarityLoss) {
  auto m = tiny_model("hrssm-nobisim");
  const Terms t = terms_of(*m, batch);
  EXPECT_TRUE(std::isnan(t.simsr));
  EXPECT_EQ(t.kl, full.kl);
  EXPECT_EQ(t.reward, full.reward);
  EXPECT_EQ(t.cont, full.cont);
  EXPECT_EQ(t.mbr, full.mbr);
  EXPECT_NEAR(full.total - t.total, full.simsr, 1e-5);
  EXPECT_TRUE(m->target_rssm);  // the EMA branch stays
}

TEST_F(HrssmVariants, NoMaskIsOneUnmaskedRssmWithBisimulationOnly) {
  auto m = tiny_model("hrssm-nomask");
  EXPECT_FALSE(m->target_encoder);
  EXPECT_FALSE(m->target_rssm);
  EXPECT_FALSE(m->projection);
  torch::manual_seed(99);
  const ModelInput in = preprocess(batch, torch::kCPU);
  auto s = m->compute_loss(in);
  EXPECT_FALSE(s.mask.defined());
  EXPECT_TRUE(torch::equal(s.image_online, in.image));
  EXPECT_FALSE(s.raw.has_value());
  EXPECT_FALSE(s.loss("mbr").defined());
  ASSERT_TRUE(s.loss("simsr").defined());
  // Rows: its posterior features (with gradient), columns: the same, detached.
  EXPECT_TRUE(s.bisim->distance.allclose(s.bisim->distance.t(), 1e-5, 1e-6));
  EXPECT_NEAR(s.model_loss.item<float>(),
              (scaled_kl(*m, s) + s.loss("reward") + s.loss("cont") + s.loss("simsr")).item<float>(), 1e-5);
  EXPECT_TRUE(torch::equal(s.start.stoch, s.post.stoch.detach()));  // imagination from the posterior
}

TEST_F(HrssmVariants, DreamerNoDecoderKeepsKlRewardContinueOnly) {
  auto nomask = tiny_model("hrssm-nomask");
  auto m = tiny_model("dreamerv3-nodecoder");
  const Terms t = terms_of(*m, batch);
  const Terms b = terms_of(*nomask, batch);
  EXPECT_TRUE(std::isnan(t.mbr));
  EXPECT_TRUE(std::isnan(t.simsr));
  EXPECT_NEAR(t.total, t.kl + t.reward + t.cont, 1e-6);
  EXPECT_EQ(t.kl, b.kl);  // same single RSSM as hrssm-nomask, minus the similarity loss
  EXPECT_NEAR(b.total - t.total, b.simsr, 1e-5);
  EXPECT_EQ(m->named_parameter_counts().count("projection"), 0u);
  EXPECT_TRUE(m->target_parameter_counts().empty());
}

TEST_F(HrssmVariants, NormPredFeedsTheHeadsNormalisedFeatures) {
  auto m = tiny_model("hrssm-normpred");
  torch::manual_seed(99);
  auto s = m->compute_loss(preprocess(batch, torch::kCPU));
  const torch::Tensor head_in = m->head_input(s.feat_online);
  EXPECT_TRUE(head_in.norm(2, -1).allclose(torch::ones({2, 8}), 1e-5, 1e-5));
  const float expected = -m->cont->dist(l2_normalize(s.feat_online, 1e-12))
                              .log_prob(torch::ones({2, 8, 1})).mean().item<float>();
  EXPECT_NEAR(s.loss("cont").item<float>(), expected, 1e-6);
  EXPECT_NE(s.loss("cont").item<float>(), full.cont);  // differs from the unnormalised heads
  EXPECT_EQ(scaled_kl(*m, s).item<float>(), full.kl);
  EXPECT_EQ(s.loss("mbr").item<float>(), full.mbr);
  EXPECT_EQ(s.loss("simsr").item<float>(), full.simsr);
  // Other variants leave the feature as it is.
  auto plain = tiny_model("hrssm");
  EXPECT_TRUE(torch::equal(plain->head_input(s.feat_online), s.feat_online));
}

TEST_F(HrssmVariants, AltSimUsesMaskedStatesOnBothSides) {
  auto m = tiny_model("hrssm-altsim");
  torch::manual_seed(99);
  auto s = m->compute_loss(preprocess(batch, torch::kCPU));
  const int64_t n = 2 * 7;
  const torch::Tensor x = s.feat_online.narrow(1, 0, 7).reshape({n, -1});
  const torch::Tensor pn = s.prior_feat_raw.narrow(1, 1, 7).reshape({n, -1});
  EXPECT_TRUE(s.bisim->distance.allclose(cosine_distance_matrix(x, x), 1e-5, 1e-6));
  EXPECT_TRUE(s.bisim->next_distance.allclose(cosine_distance_matrix(pn, pn), 1e-5, 1e-6));
  EXPECT_NE(s.loss("simsr").item<float>(), full.simsr);
  EXPECT_EQ(s.loss("mbr").item<float>(), full.mbr);
  EXPECT_EQ(s.loss("reward").item<float>(), full.reward);
  // The reference pairs are online rows vs EMA columns: not symmetric.
  auto ref = tiny_model("hrssm");
  torch::manual_seed(99);
  auto r = ref->compute_loss(preprocess(batch, torch::kCPU));
  EXPECT_FALSE(r.bisim->distance.allclose(r.bisim->distance.t(), 1e-3, 1e-3));
}

TEST_F(HrssmVariants, ZeroScaleTermsAreNotBuilt) {
  WorldModelOptions o = testing::tiny_options();
  o.loss_scales["mbr"] = 0.0;  // --nomlr
  torch::manual_seed(0);
  WorldModel model(o);
  EXPECT_FALSE(model.projection);
  EXPECT_FALSE(model.target_projection);
  const Terms t = terms_of(model, batch);
  EXPECT_TRUE(std::isnan(t.mbr));
  EXPECT_EQ(t.simsr, full.simsr);
  EXPECT_TRUE(model.options().variant.masking);
}

// hrssm-nobisim is hrssm with simsr_scale 0: the same weights, masks, samples, losses and update.
TEST_F(HrssmVariants, NoBisimIsHrssmWithSimsrScaleZero) {
  WorldModelOptions zero = testing::tiny_options("hrssm");
  zero.loss_scales["simsr"] = 0.0;
  auto step_of = [this](const WorldModelOptions& o) {
    torch::manual_seed(0);
    auto m = std::make_unique<WorldModel>(o);
    torch::manual_seed(99);
    const TrainResult r = m->train_step(batch);
    return std::make_pair(std::move(m), r.metrics);
  };
  auto [nobisim, a] = step_of(testing::tiny_options("hrssm-nobisim"));
  auto [scaled, b] = step_of(zero);
  ASSERT_EQ(a.size(), b.size());
  for (const auto& [k, v] : a) EXPECT_TRUE(torch::equal(v, b.at(k))) << k;
  EXPECT_EQ(a.count("simsr_loss"), 0u);
  const auto pa = nobisim->named_parameters(), pb = scaled->named_parameters();
  ASSERT_EQ(pa.size(), pb.size());
  for (const auto& p : pa) EXPECT_TRUE(torch::equal(p.value(), pb[p.key()])) << p.key();
}

TEST(HrssmVariantNames, UnknownAgentIsAUsageErrorNamingIt) {
  try {
    Variant::from_agent("hrssm-bogus");
    FAIL();
  } catch (const UsageError& e) {
    EXPECT_NE(std::string(e.what()).find("hrssm-bogus"), std::string::npos);
  }
  for (const auto& name : world_model_agent_names()) EXPECT_NO_THROW(Variant::from_agent(name));
  EXPECT_TRUE(Variant::from_agent("dreamerv3").image);
  EXPECT_FALSE(Variant::from_agent("dreamerv3-nodecoder").image);
}

// The UsageError's message of a world model built with `precision`, or "" when it builds.
std::string precision_error(const std::string& precision) {
  WorldModelOptions o = testing::tiny_options();
  o.precision = precision;
  try {
    WorldModel m(o);
    return "";
  } catch (const UsageError& e) {
    return e.what();
  }
}

TEST(WorldModelOptionChecks, UnknownGradHeadAndCpuHalfPrecisionAreUsageErrors) {
  WorldModelOptions o = testing::tiny_options();
  o.grad_heads = {"reward", "decodr"};
  EXPECT_THROW(WorldModel{o}, UsageError);
  EXPECT_NE(precision_error("16").find("precision 16 (float16 autocast) needs a CUDA device"), std::string::npos);
  EXPECT_NE(precision_error("64").find("must be 32, 16 or bf16, got '64'"), std::string::npos);
  // bf16 on the CPU is the products' (nn/bf16_product.h), where the CPU has them.
  if (nn::cpu_has_bf16_products()) {
    EXPECT_EQ(precision_error("bf16"), "");
  } else {
    EXPECT_NE(precision_error("bf16").find("needs oneDNN (libdnnl-dev) and a CPU with AVX512_BF16"), std::string::npos);
  }
}

// A head not in grad_heads reads a detached feature: its loss no longer reaches the encoder.
TEST(WorldModelOptionChecks, HeadsOutsideGradHeadsDoNotTrainTheRepresentation) {
  WorldModelOptions o = testing::tiny_options("dreamerv3-nodecoder");
  o.grad_heads = {"cont"};
  torch::manual_seed(0);
  WorldModel m(o);
  auto s = m.compute_loss(preprocess(tiny_batch(), torch::kCPU));
  auto trained = [](const torch::nn::Module& module) {
    for (const auto& p : module.parameters())
      if (p.grad().defined() && p.grad().abs().sum().item<float>() > 0) return true;
    return false;
  };
  s.loss("reward").backward({}, /*retain_graph=*/true);
  EXPECT_TRUE(trained(*m.reward));
  EXPECT_FALSE(trained(*m.encoder));
  s.loss("cont").backward();
  EXPECT_TRUE(trained(*m.encoder));
}

}  // namespace
}  // namespace hrssm::world
