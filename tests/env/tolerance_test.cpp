// tolerance() against closed forms of docs/tasks.md §3 for every sigmoid.
// d = distance outside the bounds / margin; v = value_at_margin (the value at d = 1).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "env/tolerance.h"

using hrssm::env::kInf;
using hrssm::env::Sigmoid;
using hrssm::env::tolerance;

namespace {

// Value at distance d below the lower bound and above the upper bound of [0, 1] with margin 2,
// checked to be the same on both sides.
double at_distance(double d, Sigmoid s, double v) {
  const double above = tolerance(1.0 + 2.0 * d, 0.0, 1.0, 2.0, s, v);
  const double below = tolerance(-2.0 * d, 0.0, 1.0, 2.0, s, v);
  EXPECT_NEAR(above, below, 1e-15) << "asymmetric at d=" << d;
  return above;
}

}  // namespace

TEST(Tolerance, BoundsAreInclusiveAndMayBeInfiniteOrEqual) {
  EXPECT_EQ(tolerance(0.5, 0.5, 2.0), 1.0);
  EXPECT_EQ(tolerance(2.0, 0.5, 2.0), 1.0);
  EXPECT_EQ(tolerance(0.0, 0.0, 0.0), 1.0);
  EXPECT_EQ(tolerance(1e12, 1.2, kInf, 0.6), 1.0);
  EXPECT_EQ(tolerance(-1e12, -kInf, 0.0, 1.0), 1.0);
  // Inside the bounds every sigmoid gives 1.
  for (Sigmoid s : {Sigmoid::Gaussian, Sigmoid::Hyperbolic, Sigmoid::LongTail, Sigmoid::Reciprocal,
                    Sigmoid::Cosine, Sigmoid::Linear, Sigmoid::Quadratic, Sigmoid::TanhSquared}) {
    EXPECT_EQ(tolerance(0.3, 0.0, 1.0, 5.0, s, 0.5), 1.0);
  }
}

TEST(Tolerance, ZeroMarginIsAnIndicator) {
  EXPECT_EQ(tolerance(std::nextafter(0.6, 0.0), 0.6, 2.0), 0.0);
  EXPECT_EQ(tolerance(std::nextafter(2.0, 3.0), 0.6, 2.0), 0.0);
  EXPECT_EQ(tolerance(-100.0, 0.6, 2.0), 0.0);
  // Hopper's standing term.
  EXPECT_EQ(tolerance(0.6, 0.6, 2.0), 1.0);
  // value_at_margin is not used (nor checked) without a margin.
  EXPECT_EQ(tolerance(5.0, 0.0, 1.0, 0.0, Sigmoid::Gaussian, 0.0), 0.0);
}

TEST(Tolerance, GaussianIsVToTheDSquared) {
  // exp(-(d s)^2 / 2) with s = sqrt(-2 ln v) equals v^(d^2).
  EXPECT_NEAR(at_distance(1.0, Sigmoid::Gaussian, 0.1), 0.1, 1e-14);
  EXPECT_NEAR(at_distance(0.5, Sigmoid::Gaussian, 0.1), std::pow(0.1, 0.25), 1e-14);
  EXPECT_NEAR(at_distance(2.0, Sigmoid::Gaussian, 0.1), 1e-4, 1e-16);
  EXPECT_NEAR(at_distance(1.5, Sigmoid::Gaussian, 0.3), std::pow(0.3, 2.25), 1e-14);
  // Walker standing: default gaussian, v = 0.1, scale 2.145966 (spec constant).
  EXPECT_NEAR(std::sqrt(-2.0 * std::log(0.1)), 2.145966, 1e-6);
  EXPECT_NEAR(tolerance(0.6, 1.2, kInf, 0.6), 0.1, 1e-14);
  EXPECT_NEAR(tolerance(0.9, 1.2, kInf, 0.6), std::pow(0.1, 0.25), 1e-14);
}

TEST(Tolerance, Hyperbolic) {
  // 1/cosh(d acosh(1/v)); cosh(2a) = 2 cosh(a)^2 - 1 = 199 for v = 0.1.
  EXPECT_NEAR(at_distance(1.0, Sigmoid::Hyperbolic, 0.1), 0.1, 1e-14);
  EXPECT_NEAR(at_distance(2.0, Sigmoid::Hyperbolic, 0.1), 1.0 / 199.0, 1e-14);
  EXPECT_NEAR(at_distance(1.0, Sigmoid::Hyperbolic, 0.5), 0.5, 1e-14);
}

TEST(Tolerance, LongTail) {
  // 1/((d s)^2 + 1), s^2 = 1/v - 1.
  EXPECT_NEAR(at_distance(1.0, Sigmoid::LongTail, 0.1), 0.1, 1e-14);
  EXPECT_NEAR(at_distance(2.0, Sigmoid::LongTail, 0.1), 1.0 / 37.0, 1e-14);
  EXPECT_NEAR(at_distance(0.5, Sigmoid::LongTail, 0.2), 1.0 / 2.0, 1e-14);
}

TEST(Tolerance, Reciprocal) {
  // 1/(|d| s + 1), s = 1/v - 1.
  EXPECT_NEAR(at_distance(1.0, Sigmoid::Reciprocal, 0.1), 0.1, 1e-14);
  EXPECT_NEAR(at_distance(2.0, Sigmoid::Reciprocal, 0.1), 1.0 / 19.0, 1e-14);
  EXPECT_NEAR(at_distance(3.0, Sigmoid::Reciprocal, 0.5), 0.25, 1e-14);
}

TEST(Tolerance, CosineReachesZeroAndStays) {
  // s = acos(2v - 1)/pi: v = 0.5 gives s = 1/2, zero from d = 2 on.
  EXPECT_NEAR(at_distance(1.0, Sigmoid::Cosine, 0.5), 0.5, 1e-14);
  EXPECT_NEAR(at_distance(0.5, Sigmoid::Cosine, 0.5), (1.0 + std::sqrt(0.5)) / 2.0, 1e-14);
  EXPECT_EQ(at_distance(2.0, Sigmoid::Cosine, 0.5), 0.0);
  EXPECT_EQ(at_distance(7.0, Sigmoid::Cosine, 0.5), 0.0);
  // v = 0: s = 1, half way at d = 1/2, zero at d = 1.
  EXPECT_NEAR(at_distance(0.5, Sigmoid::Cosine, 0.0), 0.5, 1e-14);
  EXPECT_EQ(at_distance(1.0, Sigmoid::Cosine, 0.0), 0.0);
}

TEST(Tolerance, LinearIsClippedAtZero) {
  // 1 - d (1 - v) while positive.
  EXPECT_NEAR(at_distance(1.0, Sigmoid::Linear, 0.5), 0.5, 1e-14);
  EXPECT_NEAR(at_distance(1.5, Sigmoid::Linear, 0.5), 0.25, 1e-14);
  EXPECT_EQ(at_distance(2.0, Sigmoid::Linear, 0.5), 0.0);
  EXPECT_EQ(at_distance(3.0, Sigmoid::Linear, 0.5), 0.0);
  // Walker move (speed 1, margin 1/2, v 0.5): 0 at vx <= 0, 3/4 at vx = 0.75.
  EXPECT_EQ(tolerance(0.0, 1.0, kInf, 0.5, Sigmoid::Linear, 0.5), 0.0);
  EXPECT_NEAR(tolerance(0.75, 1.0, kInf, 0.5, Sigmoid::Linear, 0.5), 0.75, 1e-14);
  // Cheetah (bound 10, margin 10, v 0) = clip(vx / 10, 0, 1).
  for (double vx : {-3.0, 0.0, 2.5, 7.0, 9.99, 10.0, 25.0}) {
    EXPECT_NEAR(tolerance(vx, 10.0, kInf, 10.0, Sigmoid::Linear, 0.0), std::clamp(vx / 10.0, 0.0, 1.0), 1e-14) << vx;
  }
}

TEST(Tolerance, QuadraticIsClippedAtZero) {
  // 1 - (d s)^2 while positive, s = sqrt(1 - v).
  EXPECT_NEAR(at_distance(0.5, Sigmoid::Quadratic, 0.0), 0.75, 1e-14);
  EXPECT_EQ(at_distance(1.0, Sigmoid::Quadratic, 0.0), 0.0);
  EXPECT_EQ(at_distance(4.0, Sigmoid::Quadratic, 0.0), 0.0);
  EXPECT_NEAR(at_distance(1.0, Sigmoid::Quadratic, 0.75), 0.75, 1e-14);
  EXPECT_EQ(at_distance(2.0, Sigmoid::Quadratic, 0.75), 0.0);
  // Hopper small control: max(0, 1 - u^2) for bounds [0, 0], margin 1.
  EXPECT_NEAR(tolerance(-0.5, 0.0, 0.0, 1.0, Sigmoid::Quadratic, 0.0), 0.75, 1e-14);
  EXPECT_EQ(tolerance(0.0, 0.0, 0.0, 1.0, Sigmoid::Quadratic, 0.0), 1.0);
}

TEST(Tolerance, TanhSquared) {
  // 1 - tanh(d atanh(sqrt(1 - v)))^2; tanh(2a) = 2t/(1+t^2), t^2 = 0.9 -> 1/361 at d = 2.
  EXPECT_NEAR(at_distance(1.0, Sigmoid::TanhSquared, 0.1), 0.1, 1e-14);
  EXPECT_NEAR(at_distance(2.0, Sigmoid::TanhSquared, 0.1), 1.0 / 361.0, 1e-14);
}

TEST(Tolerance, ValueAtMarginHoldsForEverySigmoid) {
  for (Sigmoid s : {Sigmoid::Gaussian, Sigmoid::Hyperbolic, Sigmoid::LongTail, Sigmoid::Reciprocal,
                    Sigmoid::Cosine, Sigmoid::Linear, Sigmoid::Quadratic, Sigmoid::TanhSquared}) {
    for (double v : {0.05, 0.3, 0.9}) {
      EXPECT_NEAR(at_distance(1.0, s, v), v, 1e-12) << static_cast<int>(s) << " v=" << v;
      // Decreasing in d.
      EXPECT_GT(at_distance(0.5, s, v), at_distance(1.0, s, v));
    }
  }
}

TEST(Tolerance, RejectsBadArguments) {
  EXPECT_THROW(tolerance(0.0, 1.0, 0.0), std::invalid_argument);  // lo > hi
  EXPECT_THROW(tolerance(0.0, 0.0, 1.0, -0.1), std::invalid_argument);  // negative margin
  // v must be in (0, 1) for these ...
  for (Sigmoid s : {Sigmoid::Gaussian, Sigmoid::Hyperbolic, Sigmoid::LongTail, Sigmoid::Reciprocal,
                    Sigmoid::TanhSquared}) {
    EXPECT_THROW(tolerance(5.0, 0.0, 1.0, 1.0, s, 0.0), std::invalid_argument) << static_cast<int>(s);
    EXPECT_THROW(tolerance(5.0, 0.0, 1.0, 1.0, s, 1.0), std::invalid_argument) << static_cast<int>(s);
  }
  // ... and in [0, 1) for these.
  for (Sigmoid s : {Sigmoid::Cosine, Sigmoid::Linear, Sigmoid::Quadratic}) {
    EXPECT_NO_THROW(tolerance(5.0, 0.0, 1.0, 1.0, s, 0.0)) << static_cast<int>(s);
    EXPECT_THROW(tolerance(5.0, 0.0, 1.0, 1.0, s, 1.0), std::invalid_argument) << static_cast<int>(s);
    EXPECT_THROW(tolerance(5.0, 0.0, 1.0, 1.0, s, -0.1), std::invalid_argument) << static_cast<int>(s);
  }
  // As in dm_control, a bad v is an error with a margin even when x is inside the bounds.
  EXPECT_THROW(tolerance(0.5, 0.0, 1.0, 1.0, Sigmoid::Gaussian, 1.5), std::invalid_argument);
}
