// EMA targets (docs/spec.md §5.2, 11.3): pairing, copy, exact soft-update arithmetic, freezing.
#include <gtest/gtest.h>
#include <torch/torch.h>

#include "hrssm_test_support.h"
#include "world/ema.h"

namespace hrssm::world {
namespace {

struct TwoLayers : torch::nn::Module {
  TwoLayers() {
    a = register_module("a", torch::nn::Linear(3, 2));
    b = register_module("b", torch::nn::Linear(2, 1));
    w = register_parameter("w", torch::zeros({1, 4}));
  }
  torch::nn::Linear a{nullptr}, b{nullptr};
  torch::Tensor w;
};

TEST(HrssmEma, CopiesFreezesAndSoftUpdatesExactly) {
  torch::manual_seed(1);
  TwoLayers online, target;
  EmaTarget ema(online, target);
  for (const auto& p : target.parameters()) EXPECT_FALSE(p.requires_grad());
  for (size_t i = 0; i < ema.online().size(); ++i) EXPECT_TRUE(torch::equal(ema.online()[i], ema.target()[i]));

  // Move the online weights, then one update with tau = 0.05.
  std::vector<torch::Tensor> before;
  {
    torch::NoGradGuard no_grad;
    for (auto& p : online.parameters()) p.add_(torch::randn_like(p));
    for (auto& p : target.parameters()) before.push_back(p.clone());
  }
  ema.update(0.05);
  const auto on = online.parameters();
  const auto tg = target.parameters();
  for (size_t i = 0; i < on.size(); ++i) {
    // The reference's arithmetic: tau * online + (1 - tau) * target, bit for bit.
    const torch::Tensor expected = 0.05 * on[i] + 0.95 * before[i];
    EXPECT_TRUE(torch::equal(tg[i], expected.detach())) << "parameter " << i;
  }
  // The learned initial state W moves too: every parameter takes part.
  const float w0 = target.w[0][0].item<float>();
  {
    torch::NoGradGuard no_grad;
    online.w.fill_(1.0);
  }
  ema.update(0.05);
  EXPECT_FLOAT_EQ(target.w[0][0].item<float>(), 0.05f * 1.0f + 0.95f * w0);
  // Repeated updates close (1 - 0.95^n) of the gap after n steps.
  for (int k = 0; k < 99; ++k) ema.update(0.05);
  EXPECT_NEAR(target.w[0][0].item<float>(), 1.0 - std::pow(0.95, 100) * (1.0 - w0), 1e-5);
}

TEST(HrssmEma, MismatchedModulesAreRejected) {
  TwoLayers online;
  torch::nn::Linear other(3, 2);
  EXPECT_THROW(EmaTarget(online, *other), c10::Error);
}

TEST(HrssmEma, WorldModelTargetsFollowOnlineAfterEachStep) {
  torch::manual_seed(0);
  WorldModelOptions o = testing::tiny_options();
  o.encoder_tau = 0.5;  // distinct rates show which module follows which
  o.dynamics_tau = 0.05;
  WorldModel model(o);
  // At construction the targets are exact copies.
  EXPECT_TRUE(torch::equal(model.target_rssm->W, model.rssm->W));
  EXPECT_TRUE(torch::equal(model.target_encoder->parameters()[0], model.encoder->parameters()[0]));
  auto snapshot = [](const torch::nn::Module& m) {
    std::vector<torch::Tensor> out;
    for (const auto& p : m.parameters()) out.push_back(p.clone());
    return out;
  };
  const auto rssm_before = snapshot(*model.target_rssm);
  const auto enc_before = snapshot(*model.target_encoder);
  const auto proj_before = snapshot(*model.target_projection);
  model.train_step(testing::tiny_batch());
  auto check = [](const torch::nn::Module& online, const torch::nn::Module& target,
                  const std::vector<torch::Tensor>& before, double tau, const char* what) {
    const auto on = online.parameters();
    const auto tg = target.parameters();
    bool moved = false;
    for (size_t i = 0; i < on.size(); ++i) {
      const torch::Tensor expected = tau * on[i].detach() + (1.0 - tau) * before[i];
      EXPECT_TRUE(torch::equal(tg[i], expected)) << what << " parameter " << i;
      moved |= !torch::equal(tg[i], before[i]);
      EXPECT_FALSE(tg[i].requires_grad());
    }
    EXPECT_TRUE(moved) << what;
  };
  check(*model.rssm, *model.target_rssm, rssm_before, 0.05, "target_rssm");
  check(*model.encoder, *model.target_encoder, enc_before, 0.5, "target_encoder");
  // The projection belongs to the reference's RSSM module: it follows dynamics_tau.
  check(*model.projection, *model.target_projection, proj_before, 0.05, "target_projection");
}

}  // namespace
}  // namespace hrssm::world
