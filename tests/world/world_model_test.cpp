#include <gtest/gtest.h>
#include <torch/torch.h>

#include <cmath>

#include "common/error.h"
#include "nn/bf16_product.h"
#include "nn/matmul.h"
#include "world/world_model.h"
#include "world/param_count.h"

using namespace hrssm::world;

namespace {

// A fixed, learnable batch: a bright square moving right on a dark background, a reward
// equal to the square's column, episode starts at t = 0.
Batch make_batch(int64_t B, int64_t T, int64_t size, int64_t A) {
  Batch b;
  b.image = torch::full({B, T, size, size, 3}, 30, torch::kUInt8);
  b.reward = torch::zeros({B, T});
  for (int64_t i = 0; i < B; ++i) {
    for (int64_t t = 0; t < T; ++t) {
      const int64_t col = (2 * t + 5 * i) % (size - 8);
      b.image.index_put_({i, t, torch::indexing::Slice(20, 28), torch::indexing::Slice(col, col + 8)}, 220);
      b.reward[i][t] = static_cast<float>(col) / size;
    }
  }
  b.action = torch::ones({B, T, A}) * 0.5;
  b.is_first = torch::zeros({B, T}, torch::kBool);
  b.is_first.select(1, 0).fill_(true);
  b.is_terminal = torch::zeros({B, T}, torch::kBool);
  return b;
}

}  // namespace

TEST(Preprocess, ScalesImageAndComputesCont) {
  Batch b = make_batch(1, 2, 64, 1);
  b.is_terminal[0][1] = true;
  const ModelInput in = preprocess(b, torch::kCPU);
  EXPECT_NEAR(in.image[0][0][0][0][0].item<float>(), 30.0 / 255.0 - 0.5, 1e-6);
  EXPECT_NEAR(in.image.max().item<float>(), 220.0 / 255.0 - 0.5, 1e-6);
  EXPECT_FLOAT_EQ(in.cont[0][0].item<float>(), 1.0f);
  EXPECT_FLOAT_EQ(in.cont[0][1].item<float>(), 0.0f);
  EXPECT_THROW(preprocess_image(torch::zeros({2, 2, 3}), torch::kCPU), hrssm::UsageError);
}

TEST(StateHelpers, FeatStackFlatten) {
  State s{torch::randn({2, 3, 4, 5}), torch::randn({2, 3, 6}), torch::randn({2, 3, 4, 5})};
  EXPECT_EQ(feat(s).sizes(), torch::IntArrayRef({2, 3, 26}));
  EXPECT_TRUE(torch::equal(feat(s).narrow(-1, 0, 20), s.stoch.flatten(-2, -1)));
  const State flat = s.flatten_batch();
  EXPECT_EQ(flat.stoch.sizes(), torch::IntArrayRef({6, 4, 5}));
  EXPECT_TRUE(torch::equal(flat.unflatten_batch({2, 3}).deter, s.deter));
  const State st = State::stack({s.select(1, 0), s.select(1, 2)}, 1);
  EXPECT_TRUE(torch::equal(st.logit.select(1, 1), s.logit.select(1, 2)));
}

TEST(DreamerV3WorldModel, ParameterCountsAtPaperSize) {
  WorldModel wm(WorldModelOptions::paper(6, "dreamerv3"));
  const auto c = wm.named_parameter_counts();
  EXPECT_EQ(c.at("encoder"), 690624);
  EXPECT_EQ(c.at("rssm"), 5778944);
  EXPECT_EQ(c.at("reward"), 1181439);
  EXPECT_EQ(c.at("cont"), 1051137);
  EXPECT_EQ(c.at("decoder"), 6985667);
  int64_t total = 0;
  for (const auto& p : wm.trainable_parameters()) total += p.numel();
  EXPECT_EQ(total, 690624 + 5778944 + 1181439 + 1051137 + 6985667);
  EXPECT_EQ(wm.feat_dim(), 1536);
  // Zero-initialised reward output layer: reward prediction 0 for any feature.
  EXPECT_EQ(wm.reward->mlp->out->weight.abs().max().item<float>(), 0.0f);
}

TEST(DreamerV3WorldModel, TrainStepShapesAndMetrics) {
  torch::manual_seed(0);
  WorldModel wm(WorldModelOptions::small(3));
  const Batch b = make_batch(2, 4, 64, 3);
  const TrainResult r = wm.train_step(b);
  EXPECT_EQ(r.start.stoch.sizes(), torch::IntArrayRef({2, 4, 8, 8}));
  EXPECT_EQ(r.start.deter.sizes(), torch::IntArrayRef({2, 4, 64}));
  EXPECT_FALSE(r.start.deter.requires_grad());
  for (const char* k : {"model_loss", "model_grad_norm", "image_loss", "reward_loss", "cont_loss", "kl",
                        "dyn_loss", "rep_loss", "prior_ent", "post_ent"}) {
    ASSERT_TRUE(r.metrics.count(k)) << k;
    EXPECT_EQ(r.metrics.at(k).dim(), 0) << k;
    EXPECT_FALSE(r.metrics.at(k).requires_grad()) << k;
    EXPECT_TRUE(std::isfinite(r.metrics.at(k).item<float>())) << k;
  }
  // Zero-initialised reward head: initial reward NLL is log(255) for every target.
  EXPECT_NEAR(r.metrics.at("reward_loss").item<float>(), std::log(255.0), 1e-3);
  // Free bits: dyn/rep losses are at least 1.
  EXPECT_GE(r.metrics.at("dyn_loss").item<float>(), 1.0f - 1e-6f);
  // Acting path.
  const auto e = wm.embed(b.image.select(1, 0));
  EXPECT_EQ(e.sizes(), torch::IntArrayRef({2, 1024}));
  auto [post, prior] = wm.obs_step(wm.initial(2), torch::zeros({2, 3}), e, torch::ones({2}, torch::kBool));
  EXPECT_EQ(post.deter.sizes(), torch::IntArrayRef({2, 64}));
}

TEST(DreamerV3WorldModel, SameSeedSameResult) {
  const Batch b = make_batch(2, 3, 64, 2);
  auto run = [&] {
    torch::manual_seed(7);
    WorldModel wm(WorldModelOptions::small(2));
    wm.train_step(b);
    return wm.train_step(b).metrics.at("model_loss").item<float>();
  };
  EXPECT_EQ(run(), run());
}

TEST(DreamerV3WorldModel, OverfitsFixedTinyBatch) {
  torch::manual_seed(1);
  auto o = WorldModelOptions::small(2);
  o.lr = 1e-3;  // the paper's 1e-4 needs far more than 50 steps
  WorldModel wm(o);
  const Batch b = make_batch(4, 8, 64, 2);
  const float first = wm.train_step(b).metrics.at("model_loss").item<float>();
  float last = first;
  for (int i = 0; i < 50; ++i) last = wm.train_step(b).metrics.at("model_loss").item<float>();
  EXPECT_LT(last, 0.5f * first) << "first " << first << " last " << last;  // speed: bench/wm_step.cpp, not a test
}

// precision bf16 on the CPU: the same train step with bfloat16 products (nn/bf16_product.h):
// losses within a few percent of float32's on the same weights and batch, not equal to them.
TEST(DreamerV3WorldModel, Bf16PrecisionOnTheCpuTrainsWithBf16Products) {
  if (!hrssm::nn::cpu_has_bf16_products() || !hrssm::nn::dnnl_available()) GTEST_SKIP() << "no bfloat16 products here";
  const Batch b = make_batch(2, 8, 64, 2);
  auto loss = [&](const char* precision) {
    torch::manual_seed(3);
    auto o = WorldModelOptions::small(2);
    o.precision = precision;
    WorldModel wm(o);
    return wm.train_step(b).metrics.at("model_loss").item<double>();
  };
  const double f32 = loss("32"), bf16 = loss("bf16");
  EXPECT_NE(f32, bf16);
  EXPECT_NEAR(bf16, f32, 0.03 * std::abs(f32));
}
