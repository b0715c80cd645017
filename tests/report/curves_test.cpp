// Learning curves of runs evaluated at different frames: interpolation onto a common grid
// without extrapolation, the mean and band per grid point, and scores at a frame budget.
#include "report/curves.h"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

namespace hrssm::report {
namespace {

const EvalRun kRunA = {{0, 0}, {100, 10}, {200, 30}};
const EvalRun kRunB = {{50, 5}, {150, 5}, {250, 25}};

TEST(ReportCurves, ValueAtInterpolatesInsideTheRunOnly) {
  EXPECT_DOUBLE_EQ(*value_at(kRunA, 100), 10.0);
  EXPECT_DOUBLE_EQ(*value_at(kRunA, 150), 20.0);
  EXPECT_DOUBLE_EQ(*value_at(kRunA, 25), 2.5);
  EXPECT_DOUBLE_EQ(*value_at(kRunA, 200), 30.0);
  EXPECT_FALSE(value_at(kRunA, 200.5).has_value());
  EXPECT_FALSE(value_at(kRunB, 49).has_value());
}

TEST(ReportCurves, MeanOverTheRunsThatCoverEachGridPoint) {
  const CurveBand band = mean_curve({kRunA, kRunB}, {0, 50, 100, 150, 200, 250}, {2000, 5, 0.95});
  EXPECT_EQ(band.frames, (std::vector<double>{0, 50, 100, 150, 200, 250}));
  // A: 0 5 10 20 30 -, B: - 5 5 5 15 25.
  EXPECT_EQ(band.mean, (std::vector<double>{0, 5, 7.5, 12.5, 22.5, 25}));
  EXPECT_EQ(band.runs, (std::vector<int>{1, 2, 2, 2, 2, 1}));
  // One or two runs: too few for a band.
  EXPECT_EQ(band.lower, band.mean);
  EXPECT_EQ(band.upper, band.mean);
  EXPECT_EQ(band.has_band, (std::vector<bool>(6, false)));
  EXPECT_EQ(band.bootstrap.resamples, 2000);
}

TEST(ReportCurves, ThreeRunsGiveABootstrapBandOrAStandardErrorBand) {
  const std::vector<EvalRun> runs = {{{0, 1}, {10, 1}}, {{0, 2}, {10, 2}}, {{0, 6}, {10, 3}}};
  // At 0: values 1 2 6. A resample of three 1s (or three 6s) has probability 1/27 = 3.7%, more
  // than the 2.5% tail: the 95% band is [1, 6]. With 10% tails: a mean of 4/3 (one 2, two 1s)
  // brings the lower tail to 4/27 = 14.8%, and 14/3 (one 2, two 6s) the upper one.
  const CurveBand ci = mean_curve(runs, {0, 10}, {20000, 1, 0.95});
  EXPECT_EQ(ci.has_band, (std::vector<bool>{true, true}));
  EXPECT_DOUBLE_EQ(ci.mean[0], 3.0);
  EXPECT_DOUBLE_EQ(ci.lower[0], 1.0);
  EXPECT_DOUBLE_EQ(ci.upper[0], 6.0);
  const CurveBand eighty = mean_curve(runs, {0, 10}, {20000, 1, 0.8});
  EXPECT_DOUBLE_EQ(eighty.lower[0], 4.0 / 3.0);
  EXPECT_DOUBLE_EQ(eighty.upper[0], 14.0 / 3.0);
  // At 10: values 1 2 3, standard error = sample std 1 / sqrt(3).
  const CurveBand se = mean_curve(runs, {0, 10}, {100, 1, 0.95}, BandKind::standard_error);
  EXPECT_DOUBLE_EQ(se.mean[1], 2.0);
  EXPECT_NEAR(se.lower[1], 2.0 - 1.0 / std::sqrt(3.0), 1e-12);
  EXPECT_NEAR(se.upper[1], 2.0 + 1.0 / std::sqrt(3.0), 1e-12);
  EXPECT_EQ(se.kind, BandKind::standard_error);
}

TEST(ReportCurves, EvalFramesAreTheUnionOfTheRunsEvals) {
  EXPECT_EQ(eval_frames({kRunA, kRunB}), (std::vector<double>{0, 50, 100, 150, 200, 250}));
  EXPECT_EQ(eval_frames({kRunA, kRunA}), (std::vector<double>{0, 100, 200}));
}

TEST(ReportCurves, GridPointsNoRunCoversAreLeftOut) {
  const CurveBand band = mean_curve({kRunA, kRunB}, {-10, 0, 225, 300}, {100, 0, 0.95});
  EXPECT_EQ(band.frames, (std::vector<double>{0, 225}));
  EXPECT_EQ(band.mean, (std::vector<double>{0, 20}));  // only B covers 225: 5 + 0.75 * 20
  EXPECT_EQ(band.runs, (std::vector<int>{1, 1}));
}

TEST(ReportCurves, BandIsDeterministicForASeed) {
  const std::vector<EvalRun> runs = {kRunA, kRunB, {{0, 3}, {250, 40}}};
  const auto grid = eval_frames(runs);
  const CurveBand a = mean_curve(runs, grid, {500, 3, 0.95});
  const CurveBand b = mean_curve(runs, grid, {500, 3, 0.95});
  EXPECT_EQ(a.lower, b.lower);
  EXPECT_EQ(a.upper, b.upper);
  for (std::size_t i = 0; i < a.frames.size(); ++i) {
    EXPECT_LE(a.lower[i], a.mean[i]);
    EXPECT_GE(a.upper[i], a.mean[i]);
  }
}

TEST(ReportCurves, EvalAtBudgetIsTheLastEvalAtOrBelowIt) {
  EXPECT_DOUBLE_EQ(eval_at_budget(kRunA)->value, 30.0);
  EXPECT_DOUBLE_EQ(eval_at_budget(kRunA, 150.0)->value, 10.0);
  EXPECT_DOUBLE_EQ(eval_at_budget(kRunA, 150.0)->frames, 100.0);
  EXPECT_DOUBLE_EQ(eval_at_budget(kRunA, 200.0)->value, 30.0);
  EXPECT_DOUBLE_EQ(eval_at_budget(kRunA, 1e9)->value, 30.0);
  EXPECT_DOUBLE_EQ(eval_at_budget(kRunB, 50.0)->value, 5.0);
  EXPECT_FALSE(eval_at_budget(kRunB, 10.0).has_value());
}

TEST(ReportCurves, RunsWithoutIncreasingFramesAreRejected) {
  EXPECT_THROW(value_at({{0, 1}, {0, 2}}, 0), std::invalid_argument);
  EXPECT_THROW(value_at({{10, 1}, {5, 2}}, 7), std::invalid_argument);
  EXPECT_THROW(eval_at_budget({}), std::invalid_argument);
}

}  // namespace
}  // namespace hrssm::report
