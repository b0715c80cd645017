// HRSSM world model (docs/spec.md §5): gradient map, batched raw branch, start states,
// masking inside the step, determinism, and a short fit of a fixed batch.
#include <gtest/gtest.h>
#include <torch/torch.h>

#include "hrssm_test_support.h"
#include "world/param_count.h"

namespace hrssm::world {
namespace {

using testing::tiny_batch;
using testing::tiny_model;

bool has_nonzero_grad(const torch::nn::Module& m) {
  for (const auto& p : m.parameters())
    if (p.grad().defined() && p.grad().abs().sum().item<float>() > 0) return true;
  return false;
}

TEST(HrssmWorldModel, NoGradientReachesAnyTargetParameter) {
  auto model = tiny_model();
  auto step = model->compute_loss(preprocess(tiny_batch(), torch::kCPU));
  step.model_loss.backward();
  for (const auto* m : {static_cast<torch::nn::Module*>(model->target_encoder.get()),
                        static_cast<torch::nn::Module*>(model->target_rssm.get()),
                        static_cast<torch::nn::Module*>(model->target_projection.get())}) {
    for (const auto& p : m->parameters()) {
      EXPECT_FALSE(p.requires_grad());
      EXPECT_FALSE(p.grad().defined());
    }
  }
  // ... and every online module is trained.
  EXPECT_TRUE(has_nonzero_grad(*model->encoder));
  EXPECT_TRUE(has_nonzero_grad(*model->rssm->obs_out));
  EXPECT_TRUE(has_nonzero_grad(*model->rssm->gru));
  EXPECT_TRUE(has_nonzero_grad(*model->projection));
  EXPECT_TRUE(has_nonzero_grad(*model->cont));
  // The trainable list excludes the targets.
  int64_t trainable = 0;
  for (const auto& p : model->trainable_parameters()) trainable += p.numel();
  int64_t counted = 0;
  for (const auto& [k, v] : model->named_parameter_counts()) counted += v;
  EXPECT_EQ(trainable, counted);
  const auto targets = model->target_parameter_counts();
  EXPECT_EQ(targets.at("target_encoder"), count_parameters(*model->encoder));
  EXPECT_EQ(targets.at("target_rssm"), count_parameters(*model->rssm));
  EXPECT_EQ(targets.at("target_projection"), count_parameters(*model->projection));
}

TEST(HrssmWorldModel, BisimulationGradientFlowsOnlyThroughOnlinePosteriorFeatures) {
  auto model = tiny_model();
  auto step = model->compute_loss(preprocess(tiny_batch(), torch::kCPU));
  EXPECT_FALSE(step.feat_raw.requires_grad());
  EXPECT_FALSE(step.prior_feat_raw.requires_grad());
  ASSERT_TRUE(step.prior_feat_online.requires_grad());
  const auto grads = torch::autograd::grad({step.loss("simsr")}, {step.feat_online, step.prior_feat_online},
                                           {}, /*retain_graph=*/true, /*create_graph=*/false,
                                           /*allow_unused=*/true);
  ASSERT_TRUE(grads[0].defined());
  EXPECT_GT(grads[0].abs().sum().item<float>(), 0.0f);
  EXPECT_FALSE(grads[1].defined());  // the online prior features are constants of the target
  // Backward of the similarity loss alone reaches neither the heads nor any target.
  step.loss("simsr").backward();
  EXPECT_FALSE(has_nonzero_grad(*model->reward));
  EXPECT_FALSE(has_nonzero_grad(*model->cont));
  EXPECT_FALSE(has_nonzero_grad(*model->projection));
  EXPECT_FALSE(has_nonzero_grad(*model->target_rssm));
  EXPECT_TRUE(has_nonzero_grad(*model->encoder));
}

TEST(HrssmWorldModel, LatentReconstructionGradientSkipsTargetsAndHeads) {
  auto model = tiny_model();
  auto step = model->compute_loss(preprocess(tiny_batch(), torch::kCPU));
  EXPECT_FALSE(step.proj_raw.requires_grad());
  step.loss("mbr").backward();
  EXPECT_TRUE(has_nonzero_grad(*model->projection));
  EXPECT_TRUE(has_nonzero_grad(*model->encoder));
  EXPECT_FALSE(has_nonzero_grad(*model->reward));
  EXPECT_FALSE(has_nonzero_grad(*model->target_projection));
}

// The raw branch recomputed one step at a time, with the recurrence the paper writes:
// prior from (z^raw_{t-1}, h^m_{t-1}, a_t), posterior from (h^m_t, e_t), reset at is_first.
TEST(HrssmWorldModel, BatchedRawBranchEqualsStepByStep) {
  auto model = tiny_model();
  {
    // Make the targets differ from the online modules, as after EMA steps.
    torch::NoGradGuard no_grad;
    for (auto& p : model->target_rssm->parameters()) p.add_(0.1 * torch::randn_like(p));
  }
  const Batch batch = tiny_batch(3, 8);
  const ModelInput in = preprocess(batch, torch::kCPU);
  torch::NoGradGuard no_grad;
  const torch::Tensor e_raw = model->target_encoder(in.image);
  auto [post, prior] = model->rssm->observe(model->encoder(in.image), in.action, in.is_first, false);
  const RawBranch raw = model->raw_branch(post, e_raw, in.action, in.is_first, /*sample=*/false);
  RSSM& tgt = model->target_rssm;
  const int64_t B = 3, T = 8;
  const State init = tgt->initial(B);
  State prev_post;
  for (int64_t t = 0; t < T; ++t) {
    const State p = tgt->posterior_from(post.deter.select(1, t), e_raw.select(1, t), false);
    EXPECT_TRUE(p.logit.allclose(raw.post.logit.select(1, t), 1e-5, 1e-5)) << "t=" << t;
    EXPECT_TRUE(torch::equal(p.stoch, raw.post.stoch.select(1, t))) << "t=" << t;
    EXPECT_TRUE(torch::equal(post.deter.select(1, t), raw.post.deter.select(1, t)));
    State prev = init;
    torch::Tensor action = torch::zeros({B, 2});
    if (t > 0) {
      prev = State{prev_post.stoch.clone(), post.deter.select(1, t - 1).clone(), prev_post.logit.clone()};
      action = scale_action(in.action.select(1, t)).clone();
      for (int64_t b = 0; b < B; ++b) {
        if (!in.is_first[b][t].item<bool>()) continue;
        prev.stoch[b] = init.stoch[b];
        prev.deter[b] = init.deter[b];
        action[b].zero_();
      }
    }
    const State q = tgt->img_step(prev, action, false);
    EXPECT_TRUE(q.deter.allclose(raw.prior.deter.select(1, t), 1e-5, 1e-5)) << "t=" << t;
    EXPECT_TRUE(q.logit.allclose(raw.prior.logit.select(1, t), 1e-5, 1e-5)) << "t=" << t;
    EXPECT_TRUE(torch::equal(q.stoch, raw.prior.stoch.select(1, t))) << "t=" << t;
    prev_post = p;
  }
}

TEST(HrssmWorldModel, ImaginationStartsFromTheRawPosteriorWithTheMaskBranchDeter) {
  auto model = tiny_model();
  auto step = model->compute_loss(preprocess(tiny_batch(), torch::kCPU));
  ASSERT_TRUE(step.raw.has_value());
  EXPECT_TRUE(torch::equal(step.start.stoch, step.raw->post.stoch));
  EXPECT_TRUE(torch::equal(step.start.logit, step.raw->post.logit));
  EXPECT_TRUE(torch::equal(step.start.deter, step.post.deter.detach()));
  EXPECT_FALSE(step.start.stoch.requires_grad());
  EXPECT_EQ(step.start.stoch.sizes(), (std::vector<int64_t>{2, 8, 4, 4}));
}

TEST(HrssmWorldModel, OnlineEncoderSeesTheMaskedFramesAndTheTargetTheRawOnes) {
  auto model = tiny_model();
  const ModelInput in = preprocess(tiny_batch(), torch::kCPU);
  auto step = model->compute_loss(in);
  ASSERT_TRUE(step.mask.defined());
  EXPECT_EQ(step.mask.sizes(), (std::vector<int64_t>{1, 8, 16, 16}));  // one cube for the batch
  const torch::Tensor masked = step.mask.unsqueeze(-1).expand_as(in.image) > 0.5;
  EXPECT_TRUE((step.image_online.masked_select(masked) == 0).all().item<bool>());
  EXPECT_TRUE(torch::equal(step.image_online.masked_select(~masked), in.image.masked_select(~masked)));
  EXPECT_NEAR(step.metrics.at("mask_fraction").item<float>(), 0.5f, 1e-6);  // 4x4 px patches
  torch::NoGradGuard no_grad;
  EXPECT_TRUE(step.embed_raw.allclose(model->target_encoder(in.image)));
  EXPECT_TRUE(step.embed_online.allclose(model->encoder(step.image_online)));
  // A given mask is used as is.
  const torch::Tensor none = torch::zeros_like(step.mask);
  auto unmasked = model->compute_loss(in, none);
  EXPECT_TRUE(torch::equal(unmasked.image_online, in.image));
}

TEST(HrssmWorldModel, SameSeedsGiveTheSameSteps) {
  auto run = [] {
    auto model = tiny_model("hrssm", 3);
    torch::manual_seed(42);
    std::vector<float> losses;
    for (int k = 0; k < 2; ++k) losses.push_back(model->train_step(tiny_batch()).metrics.at("model_loss").item<float>());
    return losses;
  };
  EXPECT_EQ(run(), run());
}

TEST(HrssmWorldModel, TrainStepFitsAFixedBatch) {
  torch::manual_seed(0);
  WorldModelOptions o = testing::tiny_options();
  o.lr = 1e-3;  // a few dozen steps at the paper's 1e-4 barely move the tiny model
  auto model = std::make_unique<WorldModel>(o);
  const Batch batch = tiny_batch();
  torch::manual_seed(1);
  const TrainResult first = model->train_step(batch);
  for (const char* key : {"model_loss", "kl", "dyn_loss", "rep_loss", "reward_loss", "cont_loss", "mbr_loss",
                          "simsr_loss", "model_grad_norm", "prior_ent", "post_ent"})
    ASSERT_TRUE(first.metrics.count(key)) << key;
  const float reward_first = first.metrics.at("reward_loss").item<float>();
  const float cont_first = first.metrics.at("cont_loss").item<float>();
  float reward_last = reward_first, cont_last = cont_first;
  for (int k = 0; k < 150; ++k) {
    const Metrics m = model->train_step(batch).metrics;
    reward_last = m.at("reward_loss").item<float>();
    cont_last = m.at("cont_loss").item<float>();
  }
  EXPECT_TRUE(std::isfinite(reward_last));
  // A fresh mask and fresh latent samples every step keep the losses noisy: loose bounds.
  EXPECT_LT(reward_last, 0.8f * reward_first);
  EXPECT_LT(cont_last, 0.2f * cont_first);
}

TEST(HrssmWorldModel, ActingUsesTheOnlineEncoderOnUnmaskedFrames) {
  auto model = tiny_model();
  const Batch batch = tiny_batch(2, 1);
  const torch::Tensor img = batch.image.select(1, 0);
  torch::NoGradGuard no_grad;
  EXPECT_TRUE(torch::equal(model->embed(img), model->encoder(preprocess_image(img, torch::kCPU))));
  EXPECT_TRUE(model->rssm.get() == model->rssm.get());
}

}  // namespace
}  // namespace hrssm::world
