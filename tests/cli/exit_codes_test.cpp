// The built program on bad input: exit code 2, a message on stderr that names the bad thing,
// and nothing written.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <torch/cuda.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "support/media.h"
#include "support/program.h"

namespace fs = std::filesystem;

namespace {

using Result = ::hrssm::test_support::ProgramResult;

// A fresh directory per test, removed at the end; the program runs inside it.
class ExitCodes : public ::hrssm::test_support::ProgramTest {
 protected:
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

TEST_F(ExitCodes, NegativeSteps) {
  expect_usage_error("train --preset debug --task cartpole_balance --steps -5 --logdir run", "run.steps must be >= 0");
}

TEST_F(ExitCodes, ABadRunSettingWritesNoLogdir) {
  expect_usage_error("train --preset debug --task cartpole_balance --logdir run --set run.envs=0", "run.envs must be >= 1");
}

TEST_F(ExitCodes, AnUnknownCpuMatmulIsRefused) {
  expect_usage_error("train --preset debug --task cartpole_balance --logdir run --set cpu_matmul=mkl",
                     "cpu_matmul must be auto, dnnl or blas, got 'mkl'");
  EXPECT_FALSE(fs::exists(path("run")));
}

TEST_F(ExitCodes, AnUnknownCpuNormIsRefused) {
  expect_usage_error("train --preset debug --task cartpole_balance --logdir run --set cpu_norm=fast",
                     "cpu_norm must be auto, fused or plain, got 'fast'");
  EXPECT_FALSE(fs::exists(path("run")));
}

TEST_F(ExitCodes, CudaDeviceForTrainingOnAMachineWithoutCuda) {
  if (torch::cuda::is_available()) GTEST_SKIP() << "this machine has a CUDA device";
  // The device is resolved after the logdir is locked; the fresh logdir is removed again.
  expect_usage_error("train --preset debug --task cartpole_balance --logdir run --device cuda", "no CUDA device");
}

TEST_F(ExitCodes, TrainingWithAnEmptyDistractionFolderWritesNoLogdir) {
  fs::create_directories(path("media"));
  const Result r = hrssm("train --preset debug --task cartpole_balance --logdir run --distraction video --distraction-source media");
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("'media' has no media files"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(path("run")));
}

TEST_F(ExitCodes, LogdirThatIsAFile) {
  std::ofstream(path("run")) << "keep me";
  const Result r = hrssm("train --preset debug --task cartpole_balance --logdir run");
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("logdir 'run' is not a directory"), std::string::npos) << r.err;
  EXPECT_EQ(::hrssm::test_support::read_all(path("run")), "keep me");
}

TEST_F(ExitCodes, UnwritableLogdir) {
  // /proc takes no new folders, not even from root.
  expect_usage_error("train --preset debug --task cartpole_balance --logdir /proc/hrssm-test-run", "/proc/hrssm-test-run");
}

TEST_F(ExitCodes, EmptyDistractionFolder) {
  fs::create_directories(path("media"));
  const Result r = hrssm("render --task cartpole_swingup --distraction images --distraction-source media --out D");
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("'media' has no media files"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(path("D")));
}

TEST_F(ExitCodes, DistractionSourceOfTheWrongFormat) {
  HRSSM_SKIP_WITHOUT_MEDIA();
  std::ofstream(path("clip.mp4")) << "not a video";
  const Result r = hrssm("render --task cartpole_swingup --distraction video --distraction-source clip.mp4 --out D");
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("clip.mp4: not a readable media file"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(path("D")));
}

TEST_F(ExitCodes, EglRequestedButAbsent) {
  // glvnd's libEGL finds no vendor library through this path, as on a machine without EGL drivers.
  const Result r = hrssm("render --task cartpole_swingup --gl egl --frames 2 --out D",
                         "__EGL_VENDOR_LIBRARY_FILENAMES=/nonexistent.json");
  if (r.code == 0) GTEST_SKIP() << "EGL still works here without a vendor library";
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("GL backend 'egl'"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(path("D")));
}

TEST_F(ExitCodes, ReportOfAFolderWithoutRuns) {
  fs::create_directories(path("runs"));
  const Result r = hrssm("report runs --out R");
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("runs holds no run"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(path("R")));
}

TEST_F(ExitCodes, MalformedYamlValueInAnOverride) {
  expect_usage_error("info --set env.size=[64,", "'env.size' expects a list");
}

TEST_F(ExitCodes, RunStateOfAMissingLogdir) {
  expect_usage_error("debug run-state --logdir no_such_run", "no_such_run");
}

TEST_F(ExitCodes, DumpStepOnNoRanksIsRefused) {
  expect_usage_error("debug dump-step --preset debug --nproc 0 --out dump", "--nproc must be at least 1, got 0");
}

}  // namespace
