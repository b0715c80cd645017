#include <gtest/gtest.h>
#include <torch/torch.h>

#include <cmath>

#include "agent/critic.h"
#include "nn/dist.h"

namespace hrssm::agent {
namespace {

TEST(SoftUpdate, MixesParametersWithTheFraction) {
  torch::nn::Linear target(2, 3), source(2, 3);
  {
    torch::NoGradGuard g;
    for (auto& p : target->parameters()) p.fill_(1.0);
    for (auto& p : source->parameters()) p.fill_(2.0);
  }
  soft_update(*target, *source, 0.02);
  for (const auto& p : target->parameters()) EXPECT_TRUE(torch::allclose(p, torch::full_like(p, 1.02)));
  soft_update(*target, *source, 0.02);  // 0.02 * 2 + 0.98 * 1.02
  for (const auto& p : target->parameters()) EXPECT_TRUE(torch::allclose(p, torch::full_like(p, 1.0396)));
  hard_update(*target, *source);
  for (const auto& p : target->parameters()) EXPECT_TRUE(torch::allclose(p, torch::full_like(p, 2.0)));
}

TEST(SoftUpdate, RejectsDifferentShapes) {
  torch::nn::Linear a(2, 3), b(3, 2);
  EXPECT_THROW(soft_update(*a, *b, 0.5), std::logic_error);
}

TEST(ActorLoss, HandInput) {
  const torch::Tensor adv = torch::tensor({1.0, 2.0}).view({1, 2});
  const torch::Tensor ent = torch::tensor({0.5, 0.5}).view({1, 2});
  const torch::Tensor w = torch::tensor({1.0, 0.5}).view({1, 2});
  // -mean(1 * (1 + 0.1 * 0.5), 0.5 * (2 + 0.1 * 0.5)) = -(1.05 + 1.025) / 2
  EXPECT_NEAR(actor_loss(adv, ent, w, 0.1).item<double>(), -1.0375, 1e-6);
}

TEST(ActorLoss, GradientIsWeightedAdvantageAndWeightsAreConstants) {
  torch::Tensor adv = torch::tensor({1.0, 2.0}).view({1, 2}).requires_grad_(true);
  torch::Tensor w = torch::tensor({1.0, 0.5}).view({1, 2}).requires_grad_(true);
  actor_loss(adv, torch::zeros({1, 2}), w, 3e-4).backward();
  EXPECT_NEAR(adv.grad()[0][0].item<double>(), -0.5, 1e-6);
  EXPECT_NEAR(adv.grad()[0][1].item<double>(), -0.25, 1e-6);
  EXPECT_FALSE(w.grad().defined());
}

TEST(CriticLoss, UniformLogitsGiveLog255PerTarget) {
  const torch::Tensor logits = torch::zeros({1, 2, nn::kDiscBins}, torch::requires_grad());
  const torch::Tensor returns = torch::tensor({0.3, -7.0}).view({1, 2});
  const torch::Tensor slow = torch::tensor({1.0, 2.0}).view({1, 2});
  const torch::Tensor w = torch::tensor({1.0, 0.5}).view({1, 2});
  const double l = std::log(255.0);
  EXPECT_NEAR(critic_loss(logits, returns, slow, w, 1.0).item<double>(), 0.75 * 2 * l, 1e-4);
  EXPECT_NEAR(critic_loss(logits, returns, slow, w, 0.0).item<double>(), 0.75 * l, 1e-4);
}

TEST(CriticLoss, MatchesTwohotCrossEntropyOnHandLogits) {
  // Logits that put all the mass near bin 127 (symlog 0): the loss of target 0 is small, that
  // of a far target is large; the target is a constant.
  torch::Tensor logits = torch::zeros({1, 1, nn::kDiscBins});
  logits.index_put_({0, 0, 127}, 10.0);
  logits.requires_grad_(true);
  torch::Tensor target = torch::zeros({1, 1}, torch::requires_grad());
  const torch::Tensor w = torch::ones({1, 1});
  const torch::Tensor near = critic_loss(logits, target, target, w, 0.0);
  const double expected = -(10.0 - std::log(std::exp(10.0) + 254.0));
  EXPECT_NEAR(near.item<double>(), expected, 1e-4);
  near.backward();
  EXPECT_FALSE(target.grad().defined());
  const double far = critic_loss(logits, torch::full({1, 1}, 100.0), target, w, 0.0).item<double>();
  EXPECT_GT(far, 9.0);
}

}  // namespace
}  // namespace hrssm::agent
