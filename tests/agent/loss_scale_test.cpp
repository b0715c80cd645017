// Dynamic loss scaling (nn/grad_scaler.h) and the checks between backward and step that every
// network's update shares (dist/checked_step.h), on the CPU: the scaler's arithmetic is
// torch.cuda.amp.GradScaler's, which needs no GPU to check.
#include <gtest/gtest.h>
#include <torch/torch.h>

#include <cmath>
#include <limits>

#include "dist/checked_step.h"
#include "nn/autocast.h"
#include "nn/grad_scaler.h"
#include "common/error.h"

using hrssm::nn::GradScaler;
using hrssm::nn::GradScalerOptions;
using hrssm::nn::StepVerdict;

namespace {

// A linear layer, its Adam and a fixed batch: the same update with and without a loss scale.
struct TinyProblem {
  torch::nn::Linear layer{nullptr};
  std::unique_ptr<torch::optim::Adam> adam;
  torch::Tensor x, y;

  TinyProblem() {
    torch::manual_seed(7);
    layer = torch::nn::Linear(4, 3);
    adam = std::make_unique<torch::optim::Adam>(layer->parameters(), torch::optim::AdamOptions(1e-2));
    x = torch::randn({8, 4});
    y = torch::randn({8, 3});
  }
  torch::Tensor loss() { return (layer(x) - y).pow(2).mean(); }

  // One update through check_gradient; returns its verdict.
  StepVerdict step(GradScaler& scaler, std::map<std::string, torch::Tensor>& metrics) {
    adam->zero_grad();
    const torch::Tensor l = loss();
    scaler.scale(l).backward();
    const auto checked = hrssm::dist::check_gradient(l, layer->parameters(), 100.0, scaler, nullptr, metrics, "toy");
    if (checked.verdict == StepVerdict::kStep) adam->step();
    return checked.verdict;
  }
};

}  // namespace

TEST(Precision, ConfigValuesAndTheirAutocastTypes) {
  using hrssm::nn::Precision;
  EXPECT_EQ(hrssm::nn::parse_precision("32"), Precision::kFloat32);
  EXPECT_EQ(hrssm::nn::parse_precision("16"), Precision::kFloat16);
  EXPECT_EQ(hrssm::nn::parse_precision("bf16"), Precision::kBFloat16);
  EXPECT_THROW(hrssm::nn::parse_precision("fp16"), hrssm::UsageError);
  EXPECT_THROW(hrssm::nn::parse_precision(""), hrssm::UsageError);
}

TEST(GradScaler, DisabledChangesNothing) {
  GradScaler off(false);
  const torch::Tensor loss = torch::tensor(3.5f, torch::requires_grad());
  EXPECT_TRUE(off.scale(loss).is_same(loss));
  torch::Tensor p = torch::ones({2}, torch::requires_grad());
  (p * 4).sum().backward();
  off.unscale({p});
  EXPECT_TRUE(torch::equal(p.grad(), torch::full({2}, 4.0f)));
  EXPECT_EQ(off.decide(true, true), StepVerdict::kStep);
  EXPECT_EQ(off.decide(true, false), StepVerdict::kNonFinite);  // no scale to back off: a real NaN/Inf
  EXPECT_EQ(off.decide(false, true), StepVerdict::kNonFinite);
  EXPECT_EQ(off.value(), 1.0);
  EXPECT_EQ(off.state().skipped_steps, 0);
}

TEST(GradScaler, ScalesTheLossAndUnscalesTheGradient) {
  GradScaler on(true);
  EXPECT_EQ(on.value(), 65536.0);  // torch.cuda.amp.GradScaler's init_scale, 2^16
  torch::Tensor p = torch::full({3}, 2.0f, torch::requires_grad());
  const torch::Tensor loss = (p * p).sum();  // d/dp = 2p = 4
  const torch::Tensor scaled = on.scale(loss);
  EXPECT_FLOAT_EQ(scaled.item<float>(), 12.0f * 65536.0f);
  scaled.backward();
  EXPECT_FLOAT_EQ(p.grad()[0].item<float>(), 4.0f * 65536.0f);
  on.unscale({p});
  EXPECT_TRUE(torch::equal(p.grad(), torch::full({3}, 4.0f)));  // a power of two: exact
}

TEST(GradScaler, OverflowHalvesAndSkipsGrowthDoublesAfterTheInterval) {
  GradScalerOptions options;
  options.growth_interval = 3;
  GradScaler s(true, options);
  EXPECT_EQ(s.decide(true, false), StepVerdict::kOverflow);
  EXPECT_EQ(s.value(), 32768.0);
  EXPECT_EQ(s.state().skipped_steps, 1);
  EXPECT_EQ(s.decide(true, true), StepVerdict::kStep);
  EXPECT_EQ(s.decide(true, true), StepVerdict::kStep);
  EXPECT_EQ(s.value(), 32768.0);  // two good steps: not yet
  EXPECT_EQ(s.decide(true, true), StepVerdict::kStep);
  EXPECT_EQ(s.value(), 65536.0);  // the third doubles it and starts the count again
  EXPECT_EQ(s.state().good_steps, 0);
  EXPECT_EQ(s.decide(true, true), StepVerdict::kStep);
  EXPECT_EQ(s.decide(true, false), StepVerdict::kOverflow);  // an overflow restarts the count too
  EXPECT_EQ(s.state().good_steps, 0);
  EXPECT_EQ(s.value(), 32768.0);
  EXPECT_EQ(s.state().skipped_steps, 2);
  // A non-finite loss is the model's, not the scale's: counted as such, the scale left alone.
  EXPECT_EQ(s.decide(false, false), StepVerdict::kNonFinite);
  EXPECT_EQ(s.value(), 32768.0);
  EXPECT_EQ(s.state().skipped_steps, 2);
}

TEST(GradScaler, AnOverflowAtScaleOneOrLessIsANonFiniteGradient) {
  GradScalerOptions options;
  options.init_scale = 2.0;
  GradScaler s(true, options);
  EXPECT_EQ(s.decide(true, false), StepVerdict::kOverflow);
  EXPECT_EQ(s.value(), 1.0);
  EXPECT_EQ(s.decide(true, false), StepVerdict::kNonFinite);  // infinite even unscaled
  EXPECT_EQ(s.value(), 1.0);
}

TEST(GradScaler, StateRoundTripsThroughJson) {
  GradScalerOptions options;
  options.growth_interval = 5;
  GradScaler a(true, options);
  a.decide(true, false);
  a.decide(true, true);
  a.decide(true, true);
  GradScaler b(true, options);
  b.load_json(nlohmann::json::parse(a.to_json().dump()));
  EXPECT_EQ(b.value(), 32768.0);
  EXPECT_EQ(b.state().good_steps, 2);
  EXPECT_EQ(b.state().skipped_steps, 1);
  // The restored count carries on: three more good steps reach the interval of 5.
  for (int i = 0; i < 3; ++i) b.decide(true, true);
  EXPECT_EQ(b.value(), 65536.0);
  EXPECT_THROW(b.load_json(nlohmann::json{{"scale", 1.0}}), nlohmann::json::exception);
}

TEST(CheckedStep, ScaledUpdatesEqualUnscaledOnes) {
  // A power-of-two scale multiplies and divides the float32 gradient exactly: the weights after
  // five scaled updates are bit-identical to those of five plain ones.
  TinyProblem plain, scaled;
  GradScaler off(false), on(true);
  std::map<std::string, torch::Tensor> m_plain, m_scaled;
  for (int i = 0; i < 5; ++i) {
    ASSERT_EQ(plain.step(off, m_plain), StepVerdict::kStep);
    ASSERT_EQ(scaled.step(on, m_scaled), StepVerdict::kStep);
  }
  EXPECT_TRUE(torch::equal(plain.layer->weight, scaled.layer->weight));
  EXPECT_TRUE(torch::equal(plain.layer->bias, scaled.layer->bias));
  EXPECT_EQ(m_plain.count("toy_loss_scale"), 0u);  // float32: no scale metrics
  EXPECT_FLOAT_EQ(m_scaled.at("toy_loss_scale").item<float>(), 65536.0f);
  EXPECT_FLOAT_EQ(m_scaled.at("toy_overflow").item<float>(), 0.0f);
}

TEST(CheckedStep, AForcedOverflowSkipsTheStepAndHalvesTheScale) {
  TinyProblem p;
  p.y = p.y * 1000.0;  // a loss of ~1e6
  GradScalerOptions options;
  options.init_scale = std::numeric_limits<float>::max();  // loss * scale overflows float32
  GradScaler s(true, options);
  const torch::Tensor before = p.layer->weight.detach().clone();
  std::map<std::string, torch::Tensor> metrics;
  EXPECT_EQ(p.step(s, metrics), StepVerdict::kOverflow);
  EXPECT_TRUE(torch::equal(p.layer->weight, before));  // skipped: Adam never ran
  EXPECT_DOUBLE_EQ(s.value(), std::numeric_limits<float>::max() / 2.0);
  EXPECT_FLOAT_EQ(metrics.at("toy_overflow").item<float>(), 1.0f);
  EXPECT_FLOAT_EQ(metrics.at("toy_loss_scale").item<float>(), std::numeric_limits<float>::max());
  // Halved, the scaled loss is finite again only if loss * scale fits: keep backing off until
  // it does, then the step is taken.
  int overflows = 1;
  while (p.step(s, metrics) == StepVerdict::kOverflow) ++overflows;
  EXPECT_GT(overflows, 1);
  EXPECT_FALSE(torch::equal(p.layer->weight, before));
  EXPECT_EQ(s.state().skipped_steps, overflows);
  EXPECT_FLOAT_EQ(metrics.at("toy_overflow").item<float>(), 0.0f);
}

TEST(CheckedStep, ANonFiniteLossIsNonFiniteWithOrWithoutAScale) {
  for (bool enabled : {false, true}) {
    TinyProblem p;
    p.y[0][0] = std::numeric_limits<float>::quiet_NaN();
    GradScaler s(enabled);
    std::map<std::string, torch::Tensor> metrics;
    EXPECT_EQ(p.step(s, metrics), StepVerdict::kNonFinite) << enabled;
    EXPECT_EQ(s.value(), enabled ? 65536.0 : 1.0);  // the scale is left alone
  }
}
