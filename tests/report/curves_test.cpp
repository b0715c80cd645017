// Learning curves of runs evaluated at different frames: interpolation onto a common grid
// without extrapolation, the mean and band per grid point, and scores at a frame budget.
#include "report/curves.h"

#include <gtest/gtest.h>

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

TEST(ReportCurves, FrameGridSpansAllRuns) {
  EXPECT_EQ(frame_grid({kRunA, kRunB}, 6), (std::vector<double>{0, 50, 100, 150, 200, 250}));
  EXPECT_THROW(frame_grid({kRunA}, 1), std::invalid_argument);
}

TEST(ReportCurves, MeanOverTheRunsThatCoverEachGridPoint) {
  const CurveBand band = mean_curve({kRunA, kRunB}, {0, 50, 100, 150, 200, 250}, {2000, 5, 0.95});
  EXPECT_EQ(band.frames, (std::vector<double>{0, 50, 100, 150, 200, 250}));
  // A: 0 5 10 20 30 -, B: - 5 5 5 15 25.
  EXPECT_EQ(band.mean, (std::vector<double>{0, 5, 7.5, 12.5, 22.5, 25}));
  EXPECT_EQ(band.runs, (std::vector<int>{1, 2, 2, 2, 2, 1}));
  // One run: no band. Two runs a, b: the resampled means are a, (a+b)/2 and b, each at least a
  // quarter of the time, so the 95% band is [min, max].
  EXPECT_EQ(band.lower, (std::vector<double>{0, 5, 5, 5, 15, 25}));
  EXPECT_EQ(band.upper, (std::vector<double>{0, 5, 10, 20, 30, 25}));
  EXPECT_EQ(band.bootstrap.resamples, 2000);
}

TEST(ReportCurves, GridPointsNoRunCoversAreLeftOut) {
  const CurveBand band = mean_curve({kRunA, kRunB}, {-10, 0, 225, 300}, {100, 0, 0.95});
  EXPECT_EQ(band.frames, (std::vector<double>{0, 225}));
  EXPECT_EQ(band.mean, (std::vector<double>{0, 20}));  // only B covers 225: 5 + 0.75 * 20
  EXPECT_EQ(band.runs, (std::vector<int>{1, 1}));
}

TEST(ReportCurves, BandIsDeterministicForASeed) {
  const std::vector<EvalRun> runs = {kRunA, kRunB, {{0, 3}, {250, 40}}};
  const auto grid = frame_grid(runs, 11);
  const CurveBand a = mean_curve(runs, grid, {500, 3, 0.95});
  const CurveBand b = mean_curve(runs, grid, {500, 3, 0.95});
  EXPECT_EQ(a.lower, b.lower);
  EXPECT_EQ(a.upper, b.upper);
  for (std::size_t i = 0; i < a.frames.size(); ++i) {
    EXPECT_LE(a.lower[i], a.mean[i]);
    EXPECT_GE(a.upper[i], a.mean[i]);
  }
}

TEST(ReportCurves, ScoreAtBudgetIsTheLastEvalAtOrBelowIt) {
  EXPECT_DOUBLE_EQ(score_at_budget(kRunA), 30.0);
  EXPECT_DOUBLE_EQ(score_at_budget(kRunA, 150.0), 10.0);
  EXPECT_DOUBLE_EQ(score_at_budget(kRunA, 200.0), 30.0);
  EXPECT_DOUBLE_EQ(score_at_budget(kRunA, 1e9), 30.0);
  EXPECT_DOUBLE_EQ(score_at_budget(kRunB, 50.0), 5.0);
  EXPECT_THROW(score_at_budget(kRunB, 10.0), std::invalid_argument);
}

TEST(ReportCurves, RunsWithoutIncreasingFramesAreRejected) {
  EXPECT_THROW(value_at({{0, 1}, {0, 2}}, 0), std::invalid_argument);
  EXPECT_THROW(value_at({{10, 1}, {5, 2}}, 7), std::invalid_argument);
  EXPECT_THROW(score_at_budget({}), std::invalid_argument);
}

}  // namespace
}  // namespace hrssm::report
