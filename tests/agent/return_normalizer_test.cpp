#include <gtest/gtest.h>
#include <torch/torch.h>

#include <cmath>

#include "agent/return_normalizer.h"

namespace hrssm::agent {
namespace {

TEST(ReturnNormalizer, LinearInterpolationQuantilesAndZeroStart) {
  ReturnNormalizer norm;
  EXPECT_EQ(norm->values()[0].item<float>(), 0.f);
  EXPECT_EQ(norm->values()[1].item<float>(), 0.f);
  // Values 0, 1, 2, 3: q05 = 0.05 * 3 = 0.15, q95 = 2.85 (linear interpolation of order stats).
  const ReturnScale s = norm->update(torch::tensor({3.0f, 0.0f, 2.0f, 1.0f}));
  EXPECT_NEAR(norm->values()[0].item<double>(), 0.01 * 0.15, 1e-7);
  EXPECT_NEAR(norm->values()[1].item<double>(), 0.01 * 2.85, 1e-7);
  // Warm-up: the EMA starts at zero, so the range is tiny and the scale is clipped to 1.
  EXPECT_NEAR(s.scale.item<double>(), 1.0, 1e-7);
  EXPECT_NEAR(s.offset.item<double>(), 0.0015, 1e-7);
}

TEST(ReturnNormalizer, EmaConvergesToThePercentileRange) {
  ReturnNormalizer norm;
  const torch::Tensor returns = torch::arange(0, 101, torch::kFloat32).view({1, 101});  // q05 = 5, q95 = 95
  ReturnScale s;
  const int n = 300;
  for (int i = 0; i < n; ++i) s = norm->update(returns);
  const double warm = 1.0 - std::pow(0.99, n);
  EXPECT_NEAR(norm->values()[0].item<double>(), 5.0 * warm, 1e-3);
  EXPECT_NEAR(norm->values()[1].item<double>(), 95.0 * warm, 1e-2);
  EXPECT_NEAR(s.scale.item<double>(), 90.0 * warm, 1e-2);
  EXPECT_NEAR(s.offset.item<double>(), 5.0 * warm, 1e-3);
  // current() reports without changing the state.
  EXPECT_NEAR(norm->current().scale.item<double>(), s.scale.item<double>(), 1e-6);
}

TEST(ReturnNormalizer, StateIsABufferSavedWithTheModule) {
  ReturnNormalizer a;
  a->update(torch::tensor({10.0f, 20.0f}));
  const auto buffers = a->named_buffers();
  ASSERT_TRUE(buffers.contains("values"));
  EXPECT_GT(buffers["values"][1].item<float>(), 0.f);
}

}  // namespace
}  // namespace hrssm::agent
