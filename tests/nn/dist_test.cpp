#include <gtest/gtest.h>
#include <torch/torch.h>

#include <cmath>

#include "nn/dist.h"

using namespace hrssm::nn;

namespace {

double elem(const torch::Tensor& t, int64_t i) { return t.flatten()[i].item<double>(); }

}  // namespace

TEST(Symlog, ClosedFormValues) {
  const auto x = torch::tensor({0.0, std::exp(1.0) - 1.0, -(std::exp(2.0) - 1.0), 100.0});
  const auto y = symlog(x);
  EXPECT_NEAR(elem(y, 0), 0.0, 1e-7);
  EXPECT_NEAR(elem(y, 1), 1.0, 1e-6);
  EXPECT_NEAR(elem(y, 2), -2.0, 1e-6);
  EXPECT_NEAR(elem(y, 3), std::log(101.0), 1e-5);
  EXPECT_TRUE(torch::allclose(symexp(y), x, 1e-5, 1e-5));
  EXPECT_NEAR(elem(symexp(torch::tensor({-3.0})), 0), -(std::exp(3.0) - 1.0), 1e-4);
}

TEST(Twohot, BinsAreLinspaceMinus20To20) {
  const auto b = disc_bins();
  ASSERT_EQ(b.size(0), 255);
  EXPECT_FLOAT_EQ(b[0].item<float>(), -20.0f);
  EXPECT_FLOAT_EQ(b[254].item<float>(), 20.0f);
  EXPECT_NEAR(b[1].item<float>() - b[0].item<float>(), 40.0 / 254.0, 1e-5);
  EXPECT_NEAR(b[127].item<float>(), 0.0, 1e-5);
}

TEST(Twohot, OutOfRangePutsAllMassOnEndBin) {
  const auto b = disc_bins();
  const auto t = twohot(torch::tensor({-25.0f, 25.0f}), b);
  EXPECT_FLOAT_EQ(t[0][0].item<float>(), 1.0f);
  EXPECT_FLOAT_EQ(t[0].sum().item<float>(), 1.0f);
  EXPECT_FLOAT_EQ(t[1][254].item<float>(), 1.0f);
  EXPECT_FLOAT_EQ(t[1].sum().item<float>(), 1.0f);
}

TEST(Twohot, ExactBinHitPutsWeightOneOnThatBin) {
  const auto b = disc_bins();
  for (int64_t k : {0L, 5L, 127L, 200L, 254L}) {
    const auto t = twohot(b[k].reshape({1}), b);
    EXPECT_NEAR(t[0][k].item<float>(), 1.0, 1e-6) << "bin " << k;
    EXPECT_NEAR(t[0].sum().item<float>(), 1.0, 1e-6);
  }
  // x = 0.0 lands on the centre bin 127 (its value is 0 up to float rounding).
  const auto t0 = twohot(symlog(torch::zeros({1})), b);
  EXPECT_NEAR(t0[0][127].item<float>(), 1.0, 1e-4);
}

TEST(Twohot, BetweenBinsSplitsLinearly) {
  const auto b = disc_bins();
  const double d = 40.0 / 254.0;
  const auto y = torch::tensor({b[10].item<float>() + static_cast<float>(0.25 * d)});
  const auto t = twohot(y, b);
  EXPECT_NEAR(t[0][10].item<float>(), 0.75, 1e-4);
  EXPECT_NEAR(t[0][11].item<float>(), 0.25, 1e-4);
  EXPECT_NEAR(t[0].sum().item<float>(), 1.0, 1e-6);
}

// The scatter-built targets equal the one-hot formula they replaced, to the bit: in range, on
// bins, and clipped at both ends.
TEST(Twohot, EqualsTheOneHotFormulaBitForBit) {
  torch::manual_seed(7);
  const auto b = disc_bins();
  const auto y = torch::cat({torch::randn({3, 400}) * 8.0, b.index({torch::arange(0, 255, 7)}).reshape({1, -1}).expand({3, -1}),
                             torch::tensor({-20.0f, 20.0f, -30.0f, 31.0f}).expand({3, 4})}, 1);
  const auto yy = y.unsqueeze(-1);
  const auto below = ((b <= yy).sum(-1) - 1).clamp(0, 254);
  const auto above = (255 - (b > yy).sum(-1)).clamp(0, 254);
  const auto equal = below == above;
  const auto dist_below = torch::where(equal, torch::ones_like(y), (b.index({below}) - y).abs());
  const auto dist_above = torch::where(equal, torch::ones_like(y), (b.index({above}) - y).abs());
  const auto total = dist_below + dist_above;
  const auto expected = torch::one_hot(below, 255).to(torch::kFloat) * (dist_above / total).unsqueeze(-1) +
                        torch::one_hot(above, 255).to(torch::kFloat) * (dist_below / total).unsqueeze(-1);
  const auto t = twohot(y, b);
  ASSERT_EQ(t.sizes(), expected.sizes());
  EXPECT_TRUE(torch::equal(t, expected));
  EXPECT_TRUE(equal.any().item<bool>());  // the clipped rows were exercised
}

TEST(DiscDist, LogProbMatchesHandComputation) {
  torch::manual_seed(3);
  const auto logits = torch::randn({2, 255});
  const auto ls = torch::log_softmax(logits.to(torch::kFloat64), -1);
  const double d = 40.0 / 254.0;
  const double y = -20.0 + 140 * d + 0.4 * d;  // 40% of the way from bin 140 to bin 141
  const double x = std::copysign(std::expm1(std::abs(y)), y);
  DiscDist dist(logits);
  const auto lp = dist.log_prob(torch::tensor({static_cast<float>(x), 0.0f}));
  const double expected0 = 0.6 * ls[0][140].item<double>() + 0.4 * ls[0][141].item<double>();
  const double expected1 = ls[1][127].item<double>();
  EXPECT_NEAR(lp[0].item<float>(), expected0, 2e-3);
  EXPECT_NEAR(lp[1].item<float>(), expected1, 1e-4);
  // Out of range: all mass on the end bin.
  const auto lp_far = dist.log_prob(torch::tensor({-1e12f, 1e12f}));
  EXPECT_NEAR(lp_far[0].item<float>(), ls[0][0].item<double>(), 1e-4);
  EXPECT_NEAR(lp_far[1].item<float>(), ls[1][254].item<double>(), 1e-4);
}

TEST(DiscDist, MeanIsSymexpOfExpectedBin) {
  auto logits = torch::full({3, 255}, -1e9f);
  logits[0][0] = 0.0f;  // all mass on bin 0
  logits[1][130] = 0.0f;
  logits[1][140] = 0.0f;  // half on 130, half on 140 -> symexp of bin 135
  logits[2].zero_();      // uniform -> expected bin 0 -> 0
  const auto b = disc_bins();
  const auto m = DiscDist(logits).mean();
  EXPECT_NEAR(m[0].item<float>(), -std::expm1(20.0), std::expm1(20.0) * 1e-5);
  EXPECT_NEAR(m[1].item<float>(), std::expm1(b[135].item<double>()), 1e-3);
  EXPECT_NEAR(m[2].item<float>(), 0.0, 1e-3);
  EXPECT_TRUE(torch::equal(DiscDist(logits).mode(), m));
}

TEST(OneHotDist, UnimixProbabilities) {
  auto logits = torch::zeros({2, 32});
  logits[1][3] = 1e4f;  // a near-certain softmax
  OneHotDist d(logits.unsqueeze(0), 0.01);
  EXPECT_NEAR(d.probs()[0][0][0].item<float>(), 1.0 / 32.0, 1e-7);
  EXPECT_NEAR(d.probs()[0][1][3].item<float>(), 0.99 + 0.01 / 32.0, 1e-6);
  EXPECT_NEAR(d.probs()[0][1][0].item<float>(), 0.01 / 32.0, 1e-8);
  EXPECT_TRUE(torch::allclose(d.log_probs(), d.probs().log()));
  EXPECT_TRUE(torch::allclose(d.probs().sum(-1), torch::ones({1, 2})));
}

TEST(OneHotDist, SampleIsOneHotWithGradientOfProbs) {
  torch::manual_seed(11);
  const auto logits = torch::randn({4, 3, 5}, torch::requires_grad());
  const auto weights = torch::randn({4, 3, 5});
  OneHotDist d(logits, 0.01);
  const auto s = d.sample();
  // Forward: one-hot.
  const auto fwd = s.detach();
  EXPECT_TRUE(torch::allclose(fwd.sum(-1), torch::ones({4, 3}), 0, 1e-6));
  EXPECT_TRUE(torch::allclose(fwd * (1 - fwd), torch::zeros_like(fwd), 0, 1e-6));
  const auto g_sample = torch::autograd::grad({(s * weights).sum()}, {logits})[0];
  OneHotDist d2(logits, 0.01);
  const auto g_probs = torch::autograd::grad({(d2.probs() * weights).sum()}, {logits})[0];
  EXPECT_TRUE(torch::allclose(g_sample, g_probs, 1e-5, 1e-7));
  EXPECT_GT(g_probs.abs().sum().item<float>(), 0.0f);
}

// A draw's distribution without log p (RSSM draws) samples exactly what the full one does from the
// same generator state, and refuses what needs log p.
TEST(OneHotDist, WithoutLogProbsSamplesTheSameAndRefusesLogProbs) {
  torch::manual_seed(13);
  const auto logits = torch::randn({64, 16, 16});
  const OneHotDist full(logits, 0.01);
  const OneHotDist light(logits, 0.01, /*with_log_probs=*/false);
  EXPECT_TRUE(torch::equal(full.probs(), light.probs()));
  torch::manual_seed(21);
  const auto a = full.sample();
  torch::manual_seed(21);
  const auto b = light.sample();
  EXPECT_TRUE(torch::equal(a, b));
  EXPECT_TRUE(torch::allclose(a.sum(-1), torch::ones({64, 16}), 0, 1e-6));  // (1 + p) - p, not exactly 1
  EXPECT_THROW(light.log_probs(), c10::Error);
  EXPECT_THROW(light.entropy(), c10::Error);
}

TEST(OneHotDist, SampleFrequenciesFollowProbs) {
  torch::manual_seed(5);
  const auto logits = torch::tensor({0.0f, 1.0f, 2.0f}).expand({20000, 1, 3});
  OneHotDist d(logits, 0.01);
  const auto freq = d.sample().detach().mean(0).squeeze(0);
  const auto p = d.probs()[0][0];
  EXPECT_TRUE(torch::allclose(freq, p, 0, 0.015)) << freq << p;
}

TEST(OneHotDist, ModeIsArgmaxWithGradientOfLogProbs) {
  torch::manual_seed(12);
  const auto logits = torch::randn({2, 4, 6}, torch::requires_grad());
  const auto weights = torch::randn({2, 4, 6});
  OneHotDist d(logits, 0.01);
  const auto m = d.mode();
  const auto expected = torch::one_hot(logits.argmax(-1), 6).to(torch::kFloat32);
  EXPECT_TRUE(torch::allclose(m.detach(), expected, 0, 1e-6));
  const auto g_mode = torch::autograd::grad({(m * weights).sum()}, {logits})[0];
  OneHotDist d2(logits, 0.01);
  const auto g_logp = torch::autograd::grad({(d2.log_probs() * weights).sum()}, {logits})[0];
  EXPECT_TRUE(torch::allclose(g_mode, g_logp, 1e-5, 1e-7));
}

TEST(OneHotDist, EntropyAndLogProbSumOverVariables) {
  OneHotDist uniform(torch::zeros({3, 32, 32}), 0.01);
  const auto h = uniform.entropy();
  ASSERT_EQ(h.sizes(), torch::IntArrayRef({3}));
  EXPECT_NEAR(h[0].item<float>(), 32.0 * std::log(32.0), 1e-3);
  const auto onehot = torch::one_hot(torch::zeros({3, 32}, torch::kLong), 32).to(torch::kFloat32);
  EXPECT_NEAR(uniform.log_prob(onehot)[1].item<float>(), -32.0 * std::log(32.0), 1e-3);
}

TEST(OneHotDist, KlIdenticalIsZeroAndMatchesHandValue) {
  torch::manual_seed(4);
  const auto logits = torch::randn({5, 32, 32});
  OneHotDist p(logits, 0.01);
  EXPECT_LT(kl_divergence(p, p).abs().max().item<float>(), 1e-6);

  // One variable, two classes, unimix 0.01: p = 0.99*softmax + 0.005.
  const double sp = 1.0 / (1.0 + std::exp(-1.0));  // softmax([1, 0])[0]
  const double p0 = 0.99 * sp + 0.005, p1 = 1.0 - p0;
  const double q0 = 0.99 * 0.5 + 0.005, q1 = 1.0 - q0;
  const double kl = p0 * std::log(p0 / q0) + p1 * std::log(p1 / q1);
  OneHotDist a(torch::tensor({{1.0f, 0.0f}}), 0.01);
  OneHotDist b(torch::tensor({{0.0f, 0.0f}}), 0.01);
  EXPECT_NEAR(kl_divergence(a, b).item<float>(), kl, 1e-6);
  // Two independent variables: the sum.
  OneHotDist a2(torch::tensor({{1.0f, 0.0f}, {1.0f, 0.0f}}), 0.01);
  OneHotDist b2(torch::tensor({{0.0f, 0.0f}, {0.0f, 0.0f}}), 0.01);
  EXPECT_NEAR(kl_divergence(a2, b2).item<float>(), 2 * kl, 1e-6);
}

TEST(Bernoulli, LogProbMeanAndStraightThroughMode) {
  const auto logits = torch::tensor({{0.3f}, {-2.0f}}, torch::requires_grad());
  BernoulliDist d(logits);
  const auto lp1 = d.log_prob(torch::ones({2, 1}));
  const auto lp0 = d.log_prob(torch::zeros({2, 1}));
  ASSERT_EQ(lp1.sizes(), torch::IntArrayRef({2}));
  const double s = 1.0 / (1.0 + std::exp(-0.3));
  EXPECT_NEAR(lp1[0].item<float>(), std::log(s), 1e-6);
  EXPECT_NEAR(lp0[0].item<float>(), std::log(1.0 - s), 1e-6);
  EXPECT_NEAR(d.mean()[0][0].item<float>(), s, 1e-6);
  const auto m = d.mode();
  EXPECT_FLOAT_EQ(m[0][0].item<float>(), 1.0f);
  EXPECT_FLOAT_EQ(m[1][0].item<float>(), 0.0f);
  const auto g_mode = torch::autograd::grad({m.sum()}, {logits})[0];
  const auto g_mean = torch::autograd::grad({BernoulliDist(logits).mean().sum()}, {logits})[0];
  EXPECT_TRUE(torch::allclose(g_mode, g_mean));
}

TEST(ActorNormal, StdRangeMeanAndEntropy) {
  const auto raw = torch::tensor({{0.5f, -1e4f, 1e4f, 0.0f}});  // A = 2: m = (0.5, -1e4), s = (1e4, 0)
  ActorNormal d(raw);
  EXPECT_NEAR(d.mean()[0][0].item<float>(), std::tanh(0.5), 1e-6);
  EXPECT_NEAR(d.mean()[0][1].item<float>(), -1.0, 1e-6);
  EXPECT_NEAR(d.stddev()[0][0].item<float>(), 1.0, 1e-6);  // s -> +inf
  const double std1 = 0.9 / (1.0 + std::exp(-2.0)) + 0.1;
  EXPECT_NEAR(d.stddev()[0][1].item<float>(), std1, 1e-6);
  ActorNormal low(torch::tensor({{0.0f, -1e4f}}));
  EXPECT_NEAR(low.stddev()[0][0].item<float>(), 0.1, 1e-6);  // s -> -inf
  const double c = 0.5 * std::log(2.0 * M_PI * std::exp(1.0));
  EXPECT_NEAR(d.entropy()[0].item<float>(), 2 * c + std::log(1.0) + std::log(std1), 1e-5);
  // log_prob at the mean: -log std - 0.5 log(2 pi) per dim.
  const double lp = -std::log(std1) - std::log(2.0 * M_PI);
  EXPECT_NEAR(d.log_prob(d.mode())[0].item<float>(), lp, 1e-5);
  EXPECT_TRUE(torch::equal(d.mode(), d.mean()));
}

TEST(ActorNormal, RsampleIsReparameterisedAndSeeded) {
  const auto raw = torch::zeros({1000, 4}, torch::requires_grad());
  torch::manual_seed(9);
  const auto a = ActorNormal(raw).rsample();
  torch::manual_seed(9);
  const auto b = ActorNormal(raw).rsample();
  EXPECT_TRUE(torch::equal(a, b));
  const double std0 = 0.9 / (1.0 + std::exp(-2.0)) + 0.1;
  EXPECT_NEAR(a.detach().std().item<float>(), std0, 0.05);
  // d(sample)/d(m) = 1 - tanh(0)^2 = 1 for every row.
  const auto g = torch::autograd::grad({a.narrow(1, 0, 1).sum()}, {raw})[0];
  EXPECT_TRUE(torch::allclose(g.narrow(1, 0, 1), torch::ones({1000, 1})));
}
