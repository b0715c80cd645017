#include <gtest/gtest.h>
#include <torch/torch.h>

#include <cmath>

#include "nn/init.h"

using namespace hrssm::nn;

TEST(Init, TruncNormalLinearHasRequestedStdAndBounds) {
  torch::manual_seed(1);
  torch::nn::Linear layer(1000, 500);
  trunc_normal_init_linear(layer);
  const double target = std::sqrt(1.0 / 750.0);
  const auto w = layer->weight.detach();
  EXPECT_NEAR(w.std().item<double>() / target, 1.0, 0.02);
  EXPECT_NEAR(w.mean().item<double>(), 0.0, target * 0.01);
  const double bound = 2.0 * target / kTruncNormalStdCorrection;
  EXPECT_LE(w.abs().max().item<double>(), bound + 1e-7);
  EXPECT_GT(w.abs().max().item<double>(), 0.95 * bound);  // the bound is reached: truncated
  EXPECT_EQ(layer->bias.abs().max().item<float>(), 0.0f);
}

TEST(Init, ConvUsesAbsoluteBoundsSoStdIsLarger) {
  torch::manual_seed(2);
  torch::nn::Conv2d conv(torch::nn::Conv2dOptions(64, 128, 4).bias(true));
  trunc_normal_init_conv(conv);
  const double fan_avg = 16.0 * (64 + 128) / 2.0;
  const double target = 1.1368 * std::sqrt(1.0 / fan_avg);
  EXPECT_NEAR(conv->weight.detach().std().item<double>() / target, 1.0, 0.02);
  EXPECT_EQ(conv->bias.abs().max().item<float>(), 0.0f);

  torch::nn::ConvTranspose2d deconv(torch::nn::ConvTranspose2dOptions(128, 64, 4).bias(false));
  trunc_normal_init_conv(deconv);
  EXPECT_NEAR(deconv->weight.detach().std().item<double>() / target, 1.0, 0.02);
}

TEST(Init, UniformInitRangeAndZeroScale) {
  torch::manual_seed(3);
  torch::nn::Linear layer(300, 200);
  uniform_init(layer, 1.0);
  const double limit = std::sqrt(3.0 / 250.0);
  const auto w = layer->weight.detach();
  EXPECT_LE(w.abs().max().item<double>(), limit);
  EXPECT_GT(w.abs().max().item<double>(), 0.99 * limit);
  EXPECT_NEAR(w.std().item<double>() / (limit / std::sqrt(3.0)), 1.0, 0.02);
  EXPECT_EQ(layer->bias.abs().max().item<float>(), 0.0f);

  uniform_init(layer, 0.0);
  EXPECT_EQ(layer->weight.abs().max().item<float>(), 0.0f);
}

TEST(Init, DrawsComeFromTorchGenerator) {
  torch::nn::Linear a(20, 10), b(20, 10);
  torch::manual_seed(42);
  trunc_normal_init_linear(a);
  torch::manual_seed(42);
  trunc_normal_init_linear(b);
  EXPECT_TRUE(torch::equal(a->weight, b->weight));
  torch::manual_seed(43);
  trunc_normal_init_linear(b);
  EXPECT_FALSE(torch::equal(a->weight, b->weight));
}
