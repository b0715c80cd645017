// hrssm::Rng: pinned outputs (a change of generator, seeding or fork hashing fails here),
// seeded determinism, named forks, and the ranges and moments of its distributions.
#include "common/rng.h"

#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <vector>

namespace hrssm {
namespace {

std::vector<uint64_t> draws(Rng rng, int n) {
  std::vector<uint64_t> out(n);
  for (auto& x : out) x = rng.next_u64();
  return out;
}

struct Moments {
  double mean = 0, variance = 0;
};

template <typename Draw>
Moments moments_of(int n, Draw draw) {
  double sum = 0, sum_sq = 0;
  for (int i = 0; i < n; ++i) {
    const double x = draw();
    sum += x;
    sum_sq += x * x;
  }
  const double mean = sum / n;
  return {mean, sum_sq / n - mean * mean};
}

TEST(Rng, PinnedOutputsOfSeededStreams) {
  Rng zero(0);
  EXPECT_EQ(zero.next_u64(), 1905207664160064169ULL);
  EXPECT_EQ(zero.next_u64(), 7642312046547803776ULL);

  Rng rng(42);
  EXPECT_EQ(rng.next_u64(), 6667968346354703667ULL);
  EXPECT_DOUBLE_EQ(rng.uniform(), 0.88090377493815597);
  EXPECT_EQ(rng.randint(1000), 488u);
  EXPECT_DOUBLE_EQ(rng.normal(), 0.13646344848971734);
  EXPECT_DOUBLE_EQ(rng.normal(), -2.3749434578072961);  // the cached spare of the polar pair
}

TEST(Rng, PinnedOutputsOfNamedForks) {
  const Rng root(42);
  EXPECT_EQ(root.fork("replay").next_u64(), 592241105094303320ULL);
  EXPECT_EQ(root.fork("replay", 1).next_u64(), 7634063792398260402ULL);
  EXPECT_EQ(root.fork("env").next_u64(), 308522791028913702ULL);
}

TEST(Rng, SameSeedSameStreamOtherSeedOtherStream) {
  EXPECT_EQ(draws(Rng(7), 100), draws(Rng(7), 100));
  EXPECT_NE(draws(Rng(7), 100), draws(Rng(8), 100));
  Rng reseeded(99);
  reseeded.next_u64();
  reseeded.reseed(7);
  EXPECT_EQ(draws(reseeded, 100), draws(Rng(7), 100));
  EXPECT_EQ(reseeded.seed(), 7u);
}

TEST(Rng, ForksAreStableAndDoNotDependOnTheParentsPosition) {
  Rng parent(5);
  const auto before = draws(parent.fork("masks"), 50);
  for (int i = 0; i < 1000; ++i) parent.next_u64();
  EXPECT_EQ(draws(parent.fork("masks"), 50), before);
  EXPECT_EQ(draws(Rng(5).fork("masks"), 50), before);
}

TEST(Rng, ForksWithOtherNamesIndicesOrSeedsDiffer) {
  const Rng root(5);
  const std::vector<std::vector<uint64_t>> streams{
      draws(root, 20),           draws(root.fork("a"), 20),    draws(root.fork("b"), 20),
      draws(root.fork("a", 1), 20), draws(root.fork("a", 2), 20), draws(Rng(6).fork("a"), 20)};
  std::set<uint64_t> values;
  for (const auto& s : streams) values.insert(s.begin(), s.end());
  EXPECT_EQ(values.size(), streams.size() * 20);  // no value shared between any two streams
}

TEST(Rng, ForkDoesNotAdvanceTheParent) {
  Rng parent(3);
  (void)parent.fork("x");
  EXPECT_EQ(draws(parent, 10), draws(Rng(3), 10));
}

TEST(Rng, UniformStaysInItsRangeWithUniformMoments) {
  Rng rng(11);
  const int n = 200000;
  double lo = 1, hi = 0;
  const Moments m = moments_of(n, [&] {
    const double u = rng.uniform();
    lo = std::min(lo, u);
    hi = std::max(hi, u);
    return u;
  });
  EXPECT_GE(lo, 0.0);
  EXPECT_LT(hi, 1.0);
  EXPECT_LT(lo, 1e-4);
  EXPECT_GT(hi, 1 - 1e-4);
  EXPECT_NEAR(m.mean, 0.5, 0.005);
  EXPECT_NEAR(m.variance, 1.0 / 12, 0.002);
}

TEST(Rng, UniformOnAnIntervalScalesAndShifts) {
  Rng rng(12);
  const Moments m = moments_of(100000, [&] {
    const double x = rng.uniform(-3.0, 5.0);
    EXPECT_GE(x, -3.0);
    EXPECT_LT(x, 5.0);
    return x;
  });
  EXPECT_NEAR(m.mean, 1.0, 0.05);
  EXPECT_NEAR(m.variance, 64.0 / 12, 0.1);
}

TEST(Rng, RandintCoversZeroToNMinusOneEvenly) {
  Rng rng(13);
  const int n = 7, draws_per_value = 20000;
  std::vector<int> counts(n, 0);
  for (int i = 0; i < n * draws_per_value; ++i) {
    const uint64_t k = rng.randint(n);
    ASSERT_LT(k, static_cast<uint64_t>(n));
    ++counts[k];
  }
  for (int k = 0; k < n; ++k) EXPECT_NEAR(counts[k], draws_per_value, 600) << "value " << k;
  EXPECT_EQ(Rng(1).randint(1), 0u);
}

TEST(Rng, NormalHasMeanAndStd) {
  Rng rng(14);
  const Moments standard = moments_of(200000, [&] { return rng.normal(); });
  EXPECT_NEAR(standard.mean, 0.0, 0.01);
  EXPECT_NEAR(standard.variance, 1.0, 0.01);
  const Moments shifted = moments_of(200000, [&] { return rng.normal(2.0, 0.5); });
  EXPECT_NEAR(shifted.mean, 2.0, 0.005);
  EXPECT_NEAR(shifted.variance, 0.25, 0.005);
}

TEST(Rng, StateRoundTripResumesTheStreamIncludingTheSpareNormal) {
  Rng rng(21);
  rng.normal();  // leaves a spare cached
  const Rng::State saved = rng.state();
  const double next_normal = rng.normal();
  const auto next = draws(rng, 10);
  Rng other(0);
  other.set_state(saved);
  EXPECT_EQ(other.state(), saved);
  EXPECT_EQ(other.normal(), next_normal);
  EXPECT_EQ(draws(other, 10), next);
}

TEST(Rng, Mix64IsTheSplitmix64Finaliser) {
  EXPECT_EQ(mix64(0), 16294208416658607535ULL);
  EXPECT_EQ(mix64(1), 10451216379200822465ULL);
}

}  // namespace
}  // namespace hrssm
