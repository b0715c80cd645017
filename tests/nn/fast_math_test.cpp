// The CPU kernels' float math (nn/cpu/fast_math.h) at known values and against libm in double.
#include "nn/cpu/fast_math.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace hrssm::nn::cpu {
namespace {

// |got - want| / |want| in units of float epsilon (1 ulp at 1.0).
double ulps(float got, double want) {
  return std::abs(static_cast<double>(got) - want) / std::abs(want) / std::numeric_limits<float>::epsilon();
}

TEST(FastMath, FloatFromBitsAndClamp) {
  EXPECT_EQ(float_from_bits(0x3f800000), 1.0f);
  EXPECT_EQ(float_from_bits(0x40000000), 2.0f);
  EXPECT_EQ(clamp_to(3.5f, -1.0f, true), -1.0f);
  EXPECT_EQ(clamp_to(3.5f, -1.0f, false), 3.5f);
  EXPECT_TRUE(std::isnan(clamp_to(std::nanf(""), 88.0f, true)));  // NaN stays NaN when clamped
}

TEST(FastMath, ExpAtKnownValuesAndWithinTwoUlps) {
  EXPECT_EQ(exp_f(0.0f), 1.0f);
  EXPECT_LE(ulps(exp_f(1.0f), 2.718281828459045), 2.0);
  EXPECT_LE(ulps(exp_f(-1.0f), 0.36787944117144233), 2.0);
  EXPECT_LE(ulps(exp_f(10.0f), 22026.465794806718), 2.0);
  double worst = 0.0;
  for (float x = -87.0f; x <= 88.0f; x += 0.0137f) worst = std::max(worst, ulps(exp_f(x), std::exp(double{x})));
  EXPECT_LE(worst, 2.0);
}

// Clamped to where 2^n is a normal float: no denormal, no inf.
TEST(FastMath, ExpClampsToNormalFloats) {
  EXPECT_EQ(exp_f(-1000.0f), exp_f(-87.0f));
  EXPECT_TRUE(std::isnormal(exp_f(-87.0f)));
  EXPECT_LE(ulps(exp_f(-87.0f), std::exp(-87.0)), 2.0);
  EXPECT_EQ(exp_f(1000.0f), exp_f(88.0f));
  EXPECT_TRUE(std::isfinite(exp_f(88.0f)));
  EXPECT_LE(ulps(exp_f(88.0f), std::exp(88.0)), 2.0);
  EXPECT_TRUE(std::isnan(exp_f(std::nanf(""))));
}

TEST(FastMath, SigmoidAtKnownValues) {
  EXPECT_EQ(sigmoid_f(0.0f), 0.5f);
  EXPECT_LE(ulps(sigmoid_f(2.0f), 0.8807970779778823), 3.0);
  EXPECT_LE(ulps(sigmoid_f(-2.0f), 0.11920292202211755), 3.0);
  EXPECT_EQ(sigmoid_f(100.0f), 1.0f);
  EXPECT_GT(sigmoid_f(-100.0f), 0.0f);  // 1 / (1 + exp(87)), not a denormal or 0
}

TEST(FastMath, TanhOddAndWithinFewUlpsOnBothSidesOfItsSplit) {
  EXPECT_EQ(tanh_f(0.0f), 0.0f);
  EXPECT_LE(ulps(tanh_f(0.5f), 0.46211715726000974), 3.0);   // polynomial side
  EXPECT_LE(ulps(tanh_f(1.0f), 0.7615941559557649), 3.0);    // 1 - 2 / (e^2x + 1) side
  EXPECT_LE(ulps(tanh_f(0.625f), 0.5545997223493823), 3.0);  // at the split
  EXPECT_EQ(tanh_f(20.0f), 1.0f);
  double worst = 0.0;
  for (float x = -9.0f; x <= 9.0f; x += 0.0071f) {
    if (x == 0.0f) continue;
    EXPECT_EQ(tanh_f(-x), -tanh_f(x)) << x;
    worst = std::max(worst, ulps(tanh_f(x), std::tanh(double{x})));
  }
  EXPECT_LE(worst, 4.0);
}

// The lanes are added as a tree of halves: 1e8 and -1e8 meet first, so the total is the exact 14
// where a left-to-right float sum loses the seven 1s behind 1e8 and gives 7.
TEST(FastMath, LaneTotalAddsInItsFixedTreeOrder) {
  float acc[kLanes];
  for (float& a : acc) a = 1.0f;
  acc[0] = 1e8f;
  acc[8] = -1e8f;
  float running = 0.0f;
  for (float a : acc) running += a;
  EXPECT_EQ(running, 7.0f);
  EXPECT_EQ(lane_total(acc), 14.0f);
}

}  // namespace
}  // namespace hrssm::nn::cpu
