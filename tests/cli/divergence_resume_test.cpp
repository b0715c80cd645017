// The diverging command of a new user (learning rates of 1e30) exits 3 and leaves the state from
// before the step that broke the model: `eval` loads it (finite weights: its episodes run), it
// holds gradient step 0 (the weights before the first update), and the same command with sane
// rates and --override-config resumes from it and finishes.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>

#include <nlohmann/json.hpp>

#include "support/program.h"


namespace hrssm {
namespace {

namespace fs = std::filesystem;

TEST(DivergenceResume, TheLastGoodStateIsSavedEvaluatedAndResumed) {
  const test_support::ScratchDir scratch("diverge_resume");
  const fs::path& dir = scratch.path();
  const std::string train = "train --preset debug --task cartpole_balance --threads 1 --device cpu --steps 300 "
                            "--logdir run";
  test_support::ProgramResult r =
      test_support::run_program(train + " --set model.lr=1e30 --set actor.lr=1e30 --set critic.lr=1e30", dir);
  ASSERT_EQ(r.code, 3) << r.err;
  EXPECT_NE(r.err.find("training diverged at 100 frames, gradient step 0"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("The state from before gradient step 1 is saved in "
                       "run/checkpoint.pt: the weights and optimisers of gradient step 0 (as they were at 100 frames)"),
            std::string::npos)
      << r.err;
  ASSERT_TRUE(fs::exists(dir / "run" / "checkpoint.pt"));

  r = test_support::run_program("eval --logdir run --episodes 1 --threads 1 --device cpu", dir);
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json eval = nlohmann::json::parse(r.out);
  EXPECT_EQ(eval["frames"], 100);
  EXPECT_EQ(eval["gradient_steps"], 0);
  ASSERT_EQ(eval["returns"].size(), 1u);
  EXPECT_GE(eval["returns"][0].get<double>(), 0.0);  // a finite return of a finite policy

  // The preset's rates again (the saved optimisers carried 1e30; a resume uses the config's).
  r = test_support::run_program(
      train + " --set model.lr=1e-4 --set actor.lr=3e-5 --set critic.lr=3e-5 --override-config", dir);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("resuming at 100 frames, 0 gradient steps"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("hrssm train: done at 300 frames"), std::string::npos) << r.err;
}

// Only the actor's rate is huge: its first update leaves finite weights whose imagined actions
// make the next step's draws NaN midway. The saved state is the one before that first update
// (not the broken actor it started from), so the resume with a sane rate finishes.
TEST(DivergenceResume, AStepBrokenByTheWeightsItStartedFromSavesTheStateBeforeThem) {
  const test_support::ScratchDir scratch("diverge_actor");
  const fs::path& dir = scratch.path();
  const std::string train = "train --preset debug --task cartpole_balance --threads 1 --device cpu --steps 300 "
                            "--logdir run --set 'env.size=[16, 16]' --set hrssm.patch_size=4";
  test_support::ProgramResult r = test_support::run_program(train + " --set actor.lr=1e30", dir);
  ASSERT_EQ(r.code, 3) << r.err;
  EXPECT_NE(r.err.find("gradient step 1: "), std::string::npos) << r.err;  // broke midway in the second step
  EXPECT_NE(r.err.find("The state from before gradient step 1 is saved in run/checkpoint.pt"), std::string::npos)
      << r.err;
  r = test_support::run_program(train + " --set actor.lr=3e-5 --override-config", dir);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("resuming at 100 frames, 0 gradient steps"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("hrssm train: done at 300 frames"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace hrssm
