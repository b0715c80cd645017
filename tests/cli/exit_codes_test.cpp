// The built program on bad input: exit code 2, a message on stderr that names the bad thing,
// and nothing written.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <torch/cuda.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>

#include "cli/program.h"

#ifndef HRSSM_BIN
#error "HRSSM_BIN (the path of the built hrssm) is defined by tests/CMakeLists.txt"
#endif

namespace fs = std::filesystem;

namespace {

using Result = ::hrssm::testing::ProgramResult;

// A fresh directory per test, removed at the end; the program runs inside it.
class ExitCodes : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("hrssm_exit_codes_" + std::to_string(std::random_device{}()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  fs::path path(const std::string& name) const { return dir_ / name; }

  // Runs `hrssm <args>` in the test directory (args are passed through the shell unquoted).
  Result hrssm(const std::string& args) const { return ::hrssm::testing::run_program(args, dir_); }

  // Only the captured stdout/stderr files: the command wrote nothing else.
  bool wrote_nothing() const {
    int entries = 0;
    for (const auto& e : fs::directory_iterator(dir_)) entries += e.path().filename() != "stdout.txt" && e.path().filename() != "stderr.txt";
    return entries == 0;
  }

  void expect_usage_error(const std::string& args, const std::string& named) const {
    const Result r = hrssm(args);
    EXPECT_EQ(r.code, 2) << args << "\nstderr: " << r.err;
    EXPECT_NE(r.err.find(named), std::string::npos) << args << "\nstderr: " << r.err;
    EXPECT_TRUE(wrote_nothing()) << args;
  }

  // `hrssm render <options> --out D` fails and D is not created.
  void expect_render_error(const std::string& options, const std::string& named) const {
    expect_usage_error("render " + options + " --out D", named);
    EXPECT_FALSE(fs::exists(path("D"))) << options;
  }

  fs::path dir_;
};

TEST_F(ExitCodes, TheProgramRunsAndSucceedsOnGoodInput) {
  const Result r = hrssm("tasks");
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("walker_walk"), std::string::npos);
}

TEST_F(ExitCodes, UnknownCommand) { expect_usage_error("nosuchcommand", "unknown command 'nosuchcommand'"); }

TEST_F(ExitCodes, NoCommand) { expect_usage_error("", "subcommand"); }

TEST_F(ExitCodes, UnknownOption) { expect_usage_error("tasks --no-such-option", "--no-such-option"); }

TEST_F(ExitCodes, UnknownTask) { expect_render_error("--task nosuch", "unknown task 'nosuch'"); }

TEST_F(ExitCodes, UnknownTaskOfRollout) {
  expect_usage_error("rollout --task walker_fly --out R.jsonl", "unknown task 'walker_fly'");
  EXPECT_FALSE(fs::exists(path("R.jsonl")));
}

TEST_F(ExitCodes, UnknownAgent) { expect_usage_error("info --agent nosuch", "unknown agent 'nosuch'"); }

TEST_F(ExitCodes, UnknownPreset) { expect_usage_error("info --preset nosuchpreset", "unknown config preset 'nosuchpreset'"); }

TEST_F(ExitCodes, UnknownConfigKeySuggestsTheClosestKey) {
  expect_usage_error("info --set batch_sise=1", "unknown config key 'batch_sise'; did you mean 'batch_size'?");
}

TEST_F(ExitCodes, BadNumberInAnOverride) { expect_usage_error("info --set batch_size=abc", "batch_size"); }

TEST_F(ExitCodes, BadNumberOfAnOption) { expect_render_error("--task cartpole_swingup --frames abc", "--frames"); }

TEST_F(ExitCodes, NumberOutOfRange) { expect_render_error("--task cartpole_swingup --frames 0", "--frames"); }

TEST_F(ExitCodes, UnknownDistractionMode) {
  expect_render_error("--task cartpole_swingup --distraction nosuchmode", "nosuchmode");
}

TEST_F(ExitCodes, MissingDistractionSource) {
  const std::string missing = path("missing_video.mp4").string();
  expect_render_error("--task cartpole_swingup --distraction video --distraction-source " + missing, missing);
}

TEST_F(ExitCodes, DistractionTheTaskDoesNotSupport) {
  expect_render_error("--task hopper_stand --distraction distracting_cs", "hopper_stand");
}

TEST_F(ExitCodes, EvalOfAMissingLogdir) {
  expect_usage_error("eval --logdir no_such_run", "no_such_run");
  EXPECT_FALSE(fs::exists(path("no_such_run")));
}

TEST_F(ExitCodes, EvalOfALogdirWithoutConfig) {
  fs::create_directories(path("run"));
  const Result r = hrssm("eval --logdir run");
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("'run' has no config.yaml"), std::string::npos) << r.err;
  EXPECT_TRUE(fs::is_empty(path("run")));
}

TEST_F(ExitCodes, CudaDeviceOnAMachineWithoutCuda) {
  if (torch::cuda::is_available()) GTEST_SKIP() << "this machine has a CUDA device";
  fs::create_directories(path("run"));
  std::ofstream(path("run/config.yaml")) << "seed: 0\n";  // the device is resolved before the checkpoint is read
  std::ofstream(path("run/checkpoint.pt")).put('\n');
  const Result r = hrssm("eval --logdir run --device cuda");
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("device cuda: no CUDA device"), std::string::npos) << r.err;
  EXPECT_EQ(std::distance(fs::directory_iterator(path("run")), fs::directory_iterator{}), 2);
}

}  // namespace
