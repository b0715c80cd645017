// Each --agent of the HRSSM family removes or changes exactly its own loss terms.
#include <gtest/gtest.h>
#include <torch/torch.h>

#include "common/error.h"
#include "hrssm_test_support.h"
#include "world/bisim.h"
#include "world/hrssm_losses.h"

namespace hrssm::world {
namespace {

using testing::tiny_batch;
using testing::tiny_model;

struct Terms {
  float kl, reward, cont, mbr = NAN, simsr = NAN, total;
};

// One loss evaluation; every model is built from the same torch seed and mask seed, so the
// terms a variant shares with `hrssm` are computed from the same weights, mask and samples.
Terms terms_of(HrssmWorldModel& model, const Batch& batch) {
  torch::manual_seed(99);
  auto s = model.compute_loss(preprocess(batch, torch::kCPU));
  Terms t;
  t.kl = s.kl.loss.item<float>();
  t.reward = s.reward_loss.item<float>();
  t.cont = s.cont_loss.item<float>();
  if (s.mbr_loss.defined()) t.mbr = s.mbr_loss.item<float>();
  if (s.simsr_loss.defined()) t.simsr = s.simsr_loss.item<float>();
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
  EXPECT_FALSE(s.mbr_loss.defined());
  ASSERT_TRUE(s.simsr_loss.defined());
  // Rows: its posterior features (with gradient), columns: the same, detached.
  EXPECT_TRUE(s.bisim->distance.allclose(s.bisim->distance.t(), 1e-5, 1e-6));
  EXPECT_NEAR(s.model_loss.item<float>(),
              (s.kl.loss + s.reward_loss + s.cont_loss + s.simsr_loss).item<float>(), 1e-5);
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
  EXPECT_NEAR(s.cont_loss.item<float>(), expected, 1e-6);
  EXPECT_NE(s.cont_loss.item<float>(), full.cont);  // differs from the unnormalised heads
  EXPECT_EQ(s.kl.loss.item<float>(), full.kl);
  EXPECT_EQ(s.mbr_loss.item<float>(), full.mbr);
  EXPECT_EQ(s.simsr_loss.item<float>(), full.simsr);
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
  EXPECT_NE(s.simsr_loss.item<float>(), full.simsr);
  EXPECT_EQ(s.mbr_loss.item<float>(), full.mbr);
  EXPECT_EQ(s.reward_loss.item<float>(), full.reward);
  // The reference pairs are online rows vs EMA columns: not symmetric.
  auto ref = tiny_model("hrssm");
  torch::manual_seed(99);
  auto r = ref->compute_loss(preprocess(batch, torch::kCPU));
  EXPECT_FALSE(r.bisim->distance.allclose(r.bisim->distance.t(), 1e-3, 1e-3));
}

TEST_F(HrssmVariants, ReferenceSwitchesNoMlrAndNoSimsrApplyThroughTheFactory) {
  HrssmWorldModelOptions o = testing::tiny_options();
  o.variant.latent_reconstruction = false;  // --nomlr
  torch::manual_seed(0);
  auto model = make_hrssm_world_model("hrssm", o);
  auto& h = dynamic_cast<HrssmWorldModel&>(*model);
  const Terms t = terms_of(h, batch);
  EXPECT_TRUE(std::isnan(t.mbr));
  EXPECT_EQ(t.simsr, full.simsr);
  EXPECT_TRUE(h.options().variant.masking);
}

TEST(HrssmVariantNames, UnknownAgentIsAUsageErrorNamingIt) {
  try {
    HrssmVariant::from_agent("hrssm-bogus");
    FAIL();
  } catch (const UsageError& e) {
    EXPECT_NE(std::string(e.what()).find("hrssm-bogus"), std::string::npos);
  }
  for (const auto& name : hrssm_agent_names()) EXPECT_NO_THROW(HrssmVariant::from_agent(name).validate());
  EXPECT_FALSE(is_hrssm_agent("dreamerv3"));
}

}  // namespace
}  // namespace hrssm::world
