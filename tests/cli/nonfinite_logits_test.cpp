// A run whose weights stop being finite: the NaN probabilities of the next categorical draw are
// caught before the draw (nn::checked_for_sampling; on CUDA LibTorch 2.x's multinomial would end
// the process with a device-side assert) and the run stops as diverged, exit code 3, with the
// state from before the breaking step saved (divergence_resume_test.cpp reads it back).
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>

#include "support/program.h"


namespace hrssm {
namespace {

namespace fs = std::filesystem;

TEST(NonFiniteLogits, HugeLearningRatesStopTheRunAtTheNextDraw) {
  const test_support::ScratchDir scratch("nonfinite");
  const fs::path& dir = scratch.path();
  // lr 1e30: the first update overflows the weights, the next posterior draw sees NaN.
  const test_support::ProgramResult r = test_support::run_program(
      "train --preset debug --task cartpole_balance --threads 1 --quiet --steps 400 --logdir run --device cpu "
      "--set model.lr=1e30 --set actor.lr=1e30 --set critic.lr=1e30",
      dir);
  EXPECT_EQ(r.code, 3) << r.err;
  EXPECT_NE(r.err.find("hrssm train: training diverged at "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("the probabilities of a categorical draw are NaN or Inf"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("multinomial"), std::string::npos) << "caught before torch::multinomial\n" << r.err;
  EXPECT_NE(r.err.find("The state from before gradient step 1 "), std::string::npos) << r.err;
  EXPECT_TRUE(fs::exists(dir / "run" / "checkpoint.pt"));
}

}  // namespace
}  // namespace hrssm
