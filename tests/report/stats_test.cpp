// Aggregates of score matrices against hand-computed values, and the stratified bootstrap:
// exact intervals on tiny samples, determinism, shrinkage with more runs, and coverage.
#include "report/stats.h"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "common/rng.h"

namespace hrssm::report {
namespace {

const AggregateStatistic kMean = [](const ScoreMatrix& s) { return mean(s); };
const AggregateStatistic kIqm = [](const ScoreMatrix& s) { return iqm(s); };

TEST(ReportStats, IqmOfOneToEightPooledOverTasksKeepsTheMiddleFour) {
  // 8 scores: floor(0.25 * 8) = 2 dropped at each end, leaving 3 4 5 6.
  EXPECT_DOUBLE_EQ(iqm({{8, 1, 6, 3}, {2, 7, 4, 5}}), 4.5);
}

TEST(ReportStats, IqmOfTenScoresDropsTwoAtEachEndWithoutFractionalWeights) {
  // Sorted: 1 2 3 4 6 7 8 9 10 100. floor(2.5) = 2 dropped at each end: mean of 3 4 6 7 8 9.
  // (Trimming 2.5 at each end with half weights would give 8.1.)
  EXPECT_NEAR(iqm({{10, 1, 9, 2, 8}, {3, 7, 4, 6, 100}}), 37.0 / 6.0, 1e-12);
}

TEST(ReportStats, TrimmedMeanOfThreeValuesDropsNone) {
  EXPECT_DOUBLE_EQ(trimmed_mean({9, 1, 2}, 0.25), 4.0);
  EXPECT_DOUBLE_EQ(trimmed_mean({9, 1, 2, 4}, 0.25), 3.0);
  EXPECT_THROW(trimmed_mean({}, 0.25), std::invalid_argument);
  EXPECT_THROW(trimmed_mean({1.0}, 0.5), std::invalid_argument);
}

TEST(ReportStats, MeanAndMedianAreOverPerTaskMeans) {
  // Task means 2 and 5: the mean is 3.5, not the pooled 3.
  EXPECT_DOUBLE_EQ(mean({{1, 3}, {5}}), 3.5);
  EXPECT_DOUBLE_EQ(median({{1, 3}, {5}, {10, 20, 30}}), 5.0);
  EXPECT_DOUBLE_EQ(median({{1}, {2}, {3}, {10}}), 2.5);
}

TEST(ReportStats, OptimalityGapAveragesTheShortfallBelowGamma) {
  // Shortfalls below 1: 0.8 0.1 0 0.5.
  EXPECT_NEAR(optimality_gap({{0.2, 0.9}, {1.3, 0.5}}), 0.35, 1e-12);
  // Below 0.8: 0.6 0 0 0.3.
  EXPECT_NEAR(optimality_gap({{0.2, 0.9}, {1.3, 0.5}}, 0.8), 0.225, 1e-12);
}

TEST(ReportStats, ProbabilityOfImprovementOnTwoTasksOfThreeRuns) {
  const ScoreMatrix x = {{1, 2, 3}, {5, 5, 5}};
  const ScoreMatrix y = {{2, 2, 2}, {1, 2, 6}};
  // Task 1: x=1 loses 3, x=2 ties 3 (1.5), x=3 wins 3: 4.5 / 9 = 1/2.
  // Task 2: each x=5 beats 1 and 2, loses to 6: 6 / 9 = 2/3.
  EXPECT_NEAR(probability_of_improvement(x, y), 7.0 / 12.0, 1e-12);
  EXPECT_NEAR(probability_of_improvement(y, x), 5.0 / 12.0, 1e-12);
  EXPECT_THROW(probability_of_improvement(x, {{1}}), std::invalid_argument);
}

TEST(ReportStats, ProbabilityOfImprovementIsTheMannWhitneyStatisticWithTies) {
  // scipy.stats.mannwhitneyu([1, 2, 2, 3], [2, 2, 4]).statistic = U = 4 (ties count 1/2):
  // x=1: 0; each x=2: 0.5 + 0.5 + 0 = 1; x=3: 2. U / (4 * 3) = 1/3.
  EXPECT_NEAR(probability_of_improvement({{1, 2, 2, 3}}, {{2, 2, 4}}), 1.0 / 3.0, 1e-15);
  EXPECT_NEAR(probability_of_improvement({{2, 2, 4}}, {{1, 2, 2, 3}}), 2.0 / 3.0, 1e-15);
  EXPECT_DOUBLE_EQ(probability_of_improvement({{5, 5}}, {{5, 5, 5}}), 0.5);  // all tied
}

TEST(ReportStats, PerformanceProfileIsTheFractionOfPooledScoresAboveTau) {
  // Pooled: 0.1 0.3 0.5 0.7 0.9. Above 0: 5; above 0.3: 3 (not 0.3 itself); above 0.5: 2; above 1: 0.
  const ScoreMatrix scores = {{0.1, 0.5, 0.9}, {0.3, 0.7}};
  EXPECT_EQ(performance_profile(scores, {0.0, 0.3, 0.5, 0.95, 1.0}),
            (std::vector<double>{1.0, 0.6, 0.4, 0.0, 0.0}));
  EXPECT_EQ(performance_profile({{0.2, 0.2}}, {0.1, 0.2}), (std::vector<double>{1.0, 0.0}));
}

TEST(ReportStats, StandardErrorAndFewestRuns) {
  // Sample std of 1 2 3 4 is sqrt(5/3); / sqrt(4).
  EXPECT_NEAR(standard_error({1, 2, 3, 4}), std::sqrt(5.0 / 3.0) / 2.0, 1e-15);
  EXPECT_EQ(standard_error({7}), 0.0);
  EXPECT_EQ(fewest_runs({{1, 2, 3}, {4, 5}, {6, 7, 8, 9}}), 2);
}

TEST(ReportStats, QuantileInterpolatesLinearly) {
  EXPECT_DOUBLE_EQ(quantile_of_sorted({1, 2, 3, 4}, 0.25), 1.75);
  EXPECT_DOUBLE_EQ(quantile_of_sorted({1, 2, 3, 4}, 0.5), 2.5);
  EXPECT_DOUBLE_EQ(quantile_of_sorted({1, 2, 3, 4}, 1.0), 4.0);
}

TEST(ReportStats, NormalisationDividesByTheTaskRange) {
  ScoreNormalisation normalisation;
  normalisation.per_task["cartpole_swingup"] = {100.0, 900.0};
  EXPECT_DOUBLE_EQ(normalisation.normalise("walker_walk", 500.0), 0.5);
  EXPECT_DOUBLE_EQ(normalisation.normalise("cartpole_swingup", 300.0), 0.25);
}

TEST(ReportStats, EmptyScoresAreRejected) {
  EXPECT_THROW(mean({}), std::invalid_argument);
  EXPECT_THROW(iqm({{1.0}, {}}), std::invalid_argument);
}

TEST(ReportBootstrap, TwoRunTaskGivesTheHandComputedPercentiles) {
  // Resampled means of {0, 1}: 0 w.p. 1/4, 0.5 w.p. 1/2, 1 w.p. 1/4.
  const ScoreMatrix scores = {{0.0, 1.0}};
  const Estimate wide = stratified_bootstrap_ci(scores, kMean, {20000, 3, 0.95});
  EXPECT_DOUBLE_EQ(wide.point, 0.5);
  EXPECT_DOUBLE_EQ(wide.lower, 0.0);  // the 2.5% quantile lies among the zeros
  EXPECT_DOUBLE_EQ(wide.upper, 1.0);
  // 40% interval: the 30% and 70% quantiles both fall among the halves.
  const Estimate narrow = stratified_bootstrap_ci(scores, kMean, {20000, 3, 0.4});
  EXPECT_DOUBLE_EQ(narrow.lower, 0.5);
  EXPECT_DOUBLE_EQ(narrow.upper, 0.5);
}

TEST(ReportBootstrap, ConstantTasksGiveAZeroWidthInterval) {
  const Estimate e = stratified_bootstrap_ci({{0.3, 0.3}, {0.7, 0.7, 0.7}}, kIqm, {500, 1, 0.95});
  EXPECT_DOUBLE_EQ(e.lower, e.point);
  EXPECT_DOUBLE_EQ(e.upper, e.point);
}

TEST(ReportBootstrap, DeterministicForASeedAndStatesItsSettings) {
  const ScoreMatrix scores = {{0.1, 0.5, 0.9, 0.4}, {0.2, 0.3, 0.8, 0.6}};
  const Estimate a = stratified_bootstrap_ci(scores, kIqm, {1000, 7, 0.95});
  const Estimate b = stratified_bootstrap_ci(scores, kIqm, {1000, 7, 0.95});
  const Estimate c = stratified_bootstrap_ci(scores, kIqm, {1000, 8, 0.95});
  EXPECT_EQ(a.lower, b.lower);
  EXPECT_EQ(a.upper, b.upper);
  EXPECT_TRUE(a.lower != c.lower || a.upper != c.upper);
  EXPECT_EQ(a.bootstrap.resamples, 1000);
  EXPECT_EQ(a.bootstrap.seed, 7u);
  EXPECT_DOUBLE_EQ(a.bootstrap.confidence, 0.95);
  EXPECT_DOUBLE_EQ(a.point, iqm(scores));
  EXPECT_LE(a.lower, a.point);
  EXPECT_GE(a.upper, a.point);
  EXPECT_LT(a.lower, a.upper);
}

TEST(ReportBootstrap, IntervalShrinksWithMoreRuns) {
  const std::vector<double> four = {0.1, 0.4, 0.6, 0.9};
  std::vector<double> sixteen;
  for (int i = 0; i < 4; ++i) sixteen.insert(sixteen.end(), four.begin(), four.end());
  const Estimate few = stratified_bootstrap_ci({four, four}, kMean, {4000, 2, 0.95});
  const Estimate many = stratified_bootstrap_ci({sixteen, sixteen}, kMean, {4000, 2, 0.95});
  EXPECT_DOUBLE_EQ(few.point, many.point);
  // The standard error halves with four times the runs.
  EXPECT_LT(many.upper - many.lower, 0.65 * (few.upper - few.lower));
}

TEST(ReportBootstrap, NinetyFivePercentIntervalOfTheMeanCoversTheTrueMean) {
  // 200 samples of 20 runs from N(0.5, 0.2). The percentile interval covers somewhat less than
  // its nominal 95% on small samples (184 of 200 here; 179 with 10 runs).
  const double true_mean = 0.5;
  Rng data(12345);
  int covered = 0;
  const int repetitions = 200;
  for (int rep = 0; rep < repetitions; ++rep) {
    std::vector<double> runs(20);
    for (auto& r : runs) r = data.normal(true_mean, 0.2);
    const Estimate e = stratified_bootstrap_ci({runs}, kMean, {1000, uint64_t(rep), 0.95});
    covered += e.lower <= true_mean && true_mean <= e.upper;
  }
  EXPECT_GE(covered, 176);  // 88%
  EXPECT_LE(covered, 198);  // 99%
}

TEST(ReportBootstrap, ProbabilityOfImprovementIntervalResamplesBothAgents) {
  const PairStatistic poi = [](const ScoreMatrix& a, const ScoreMatrix& b) {
    return probability_of_improvement(a, b);
  };
  const Estimate dominant = stratified_bootstrap_ci({{5, 6}, {7, 8}}, {{1, 2}, {3, 4}}, poi,
                                                    {500, 0, 0.95});
  EXPECT_DOUBLE_EQ(dominant.point, 1.0);
  EXPECT_DOUBLE_EQ(dominant.lower, 1.0);
  EXPECT_DOUBLE_EQ(dominant.upper, 1.0);
  const ScoreMatrix x = {{1, 2, 3}, {5, 5, 5}}, y = {{2, 2, 2}, {1, 2, 6}};
  const Estimate mixed = stratified_bootstrap_ci(x, y, poi, {2000, 4, 0.95});
  EXPECT_NEAR(mixed.point, 7.0 / 12.0, 1e-12);
  EXPECT_LT(mixed.lower, mixed.point);
  EXPECT_GT(mixed.upper, mixed.point);
}

TEST(ReportBootstrap, StandardAggregatesInOrderWithTheirPointEstimates) {
  const ScoreMatrix scores = {{0.2, 0.9, 0.4}, {1.3, 0.5, 0.6}};
  const auto estimates = aggregate_estimates(scores, {300, 9, 0.95});
  ASSERT_EQ(estimates.size(), 4u);
  EXPECT_EQ(estimates[0].name, "Mean");
  EXPECT_EQ(estimates[1].name, "Median");
  EXPECT_EQ(estimates[2].name, "IQM");
  EXPECT_EQ(estimates[3].name, "Optimality gap");
  EXPECT_DOUBLE_EQ(estimates[0].estimate.point, mean(scores));
  EXPECT_DOUBLE_EQ(estimates[1].estimate.point, median(scores));
  EXPECT_DOUBLE_EQ(estimates[2].estimate.point, iqm(scores));
  EXPECT_DOUBLE_EQ(estimates[3].estimate.point, optimality_gap(scores));
  for (const auto& e : estimates) EXPECT_EQ(e.estimate.bootstrap.resamples, 300);
}

TEST(ReportBootstrap, FewerThanThreeRunsOnATaskGiveNoInterval) {
  const Estimate two = interval_if_enough_runs({{0.2, 0.8}, {0.1, 0.4, 0.7}}, kMean, {500, 0, 0.95});
  EXPECT_FALSE(two.has_interval);
  EXPECT_EQ(two.fewest_runs, 2);
  EXPECT_DOUBLE_EQ(two.point, 0.45);  // task means 0.5 and 0.4
  EXPECT_EQ(two.lower, two.point);
  EXPECT_EQ(two.upper, two.point);
  const Estimate three = interval_if_enough_runs({{0.2, 0.8, 0.5}, {0.1, 0.4, 0.7}}, kMean, {500, 0, 0.95});
  EXPECT_TRUE(three.has_interval);
  EXPECT_EQ(three.fewest_runs, 3);
  EXPECT_LT(three.lower, three.upper);
  const PairStatistic poi = [](const ScoreMatrix& a, const ScoreMatrix& b) { return probability_of_improvement(a, b); };
  // 2 against 2 runs that do not overlap: P = 1, and no interval rather than [1, 1].
  const Estimate p = interval_if_enough_runs({{5, 6}}, {{1, 2}}, poi, {500, 0, 0.95});
  EXPECT_FALSE(p.has_interval);
  EXPECT_DOUBLE_EQ(p.point, 1.0);
  for (const auto& e : aggregate_estimates({{0.2, 0.9}}, {100, 0, 0.95})) EXPECT_FALSE(e.estimate.has_interval);
}

TEST(ReportBootstrap, ProfileBandsHoldThePointAndCollapseOnConstantScores) {
  const std::vector<double> taus = {0.0, 0.25, 0.5, 0.75};
  const VectorStatistic profile = [&](const ScoreMatrix& s) { return performance_profile(s, taus); };
  const Bands constant = stratified_bootstrap_bands({{0.3, 0.3, 0.3}, {0.6, 0.6, 0.6}}, profile, {400, 2, 0.95});
  EXPECT_EQ(constant.point, (std::vector<double>{1.0, 1.0, 0.5, 0.0}));
  EXPECT_EQ(constant.lower, constant.point);
  EXPECT_EQ(constant.upper, constant.point);
  // One task of 0 0 1 1: above 0.5 are 2 of 4. A resample has k ones, k ~ Binomial(4, 1/2):
  // P(k = 0) = P(k = 4) = 1/16 > 2.5%, so the 95% band at tau = 0.5 is [0, 1].
  const Bands mixed = stratified_bootstrap_bands({{0, 0, 1, 1}}, profile, {20000, 3, 0.95});
  EXPECT_DOUBLE_EQ(mixed.point[2], 0.5);
  EXPECT_DOUBLE_EQ(mixed.lower[2], 0.0);
  EXPECT_DOUBLE_EQ(mixed.upper[2], 1.0);
  // 60% interval (20% tails): P(k <= 1) = 5/16 = 31% > 20% and P(k = 0) = 6% < 20%: [0.25, 0.75].
  const Bands sixty = stratified_bootstrap_bands({{0, 0, 1, 1}}, profile, {20000, 3, 0.6});
  EXPECT_DOUBLE_EQ(sixty.lower[2], 0.25);
  EXPECT_DOUBLE_EQ(sixty.upper[2], 0.75);
}

TEST(ReportBootstrap, NinetyFivePercentIntervalOfTheIqmCoversTheTrueIqm) {
  // 150 samples of 3 tasks x 10 runs from N(0.5, 0.2): the population IQM is the mean, 0.5.
  Rng data(777);
  int covered = 0;
  const int repetitions = 150;
  for (int rep = 0; rep < repetitions; ++rep) {
    ScoreMatrix scores(3, std::vector<double>(10));
    for (auto& task : scores)
      for (auto& r : task) r = data.normal(0.5, 0.2);
    const Estimate e = stratified_bootstrap_ci(scores, kIqm, {1000, uint64_t(rep), 0.95});
    covered += e.lower <= 0.5 && 0.5 <= e.upper;
  }
  EXPECT_GE(covered, 130);  // 87%
  EXPECT_LE(covered, 149);
}

TEST(ReportBootstrap, RejectsBadSettings) {
  EXPECT_THROW(stratified_bootstrap_ci({{1.0}}, kMean, {0, 0, 0.95}), std::invalid_argument);
  EXPECT_THROW(stratified_bootstrap_ci({{1.0}}, kMean, {10, 0, 1.0}), std::invalid_argument);
}

}  // namespace
}  // namespace hrssm::report
