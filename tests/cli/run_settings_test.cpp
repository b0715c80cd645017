// A run directory is enough to reproduce, resume and evaluate a run: the settings a run was
// trained with (here a video distraction from a generated clip) are what `eval`, `probe` and a
// resume use, and a resume that contradicts them is refused with both values named.
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cli/run_setup.h"
#include "common/config.h"
#include "common/process_tuning.h"
#include "io/video_writer.h"
#include "support/media.h"
#include "support/program.h"

namespace hrssm {
namespace {

namespace fs = std::filesystem;

using Result = test_support::ProgramResult;
using test_support::read_all;

class RunSettingsTest : public test_support::ProgramTest {
 protected:
  void SetUp() override {
#ifndef HRSSM_NO_MEDIA  // a media-free build writes no video: the tests that use the clip skip
    write_clip(clip_);
#endif
  }

  // 24 frames of a moving bright bar on a dark field: something the background keyer can show.
  static void write_clip(const std::string& path) {
    const int side = 32;
    io::VideoWriter writer(path, side, side, 10.0);
    std::vector<uint8_t> rgb(side * side * 3);
    for (int f = 0; f < 24; ++f) {
      for (int y = 0; y < side; ++y)
        for (int x = 0; x < side; ++x)
          for (int c = 0; c < 3; ++c) rgb[(y * side + x) * 3 + c] = ((x + f) % 8 < 3) ? 230 : 20 + 10 * c;
      writer.write(rgb.data());
    }
    writer.close();
  }

  std::string train_args(const std::string& extra) const {
    return "train --preset debug --task cartpole_swingup --threads 1 --quiet --logdir " + logdir_ + " " + extra;
  }

  Config saved() const { return Config::from_yaml_file(logdir_ + "/config.yaml"); }

  const std::string clip_ = (dir_ / "clip.mp4").string(), logdir_ = (dir_ / "run").string();
};

// The train header names the malloc the program runs on: tcmalloc where the build linked it
// (CMakeLists.txt's HRSSM_TCMALLOC, when libgoogle-perftools-dev is installed), glibc's otherwise;
// tcmalloc's heap is on huge pages wherever the kernel's transparent huge pages allow madvise.
TEST_F(RunSettingsTest, TrainNamesTheAllocatorItRunsOn) {
  const Result r = hrssm("train --preset debug --task cartpole_swingup --threads 1 --steps 40 --logdir " + logdir_);
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string malloc = HRSSM_EXPECT_MALLOC;
  const bool huge = malloc == "tcmalloc" && transparent_huge_pages_enabled();
  EXPECT_NE(r.err.find(", malloc: " + malloc + (huge ? ", huge pages" : "") + "), "), std::string::npos) << r.err;
}

// threads: 0 reads OMP_NUM_THREADS (ctest sets it per test) before falling back to the cores;
// a positive setting wins, and a value that is not a positive integer is ignored.
TEST(ResolveThreads, ZeroTakesOmpNumThreadsThenTheCores) {
  EXPECT_EQ(cli::resolve_threads(0, "3", 16), 3);
  EXPECT_EQ(cli::resolve_threads(0, nullptr, 16), 16);
  EXPECT_EQ(cli::resolve_threads(4, "3", 16), 4);
  for (const char* bad : {"", "0", "-2", "2x", "many"}) EXPECT_EQ(cli::resolve_threads(0, bad, 16), 16) << bad;
  EXPECT_EQ(cli::resolve_threads(0, nullptr, 0), 1);  // hardware_concurrency may be unknown
}

TEST_F(RunSettingsTest, TrainWithThreadsZeroRunsOnOmpNumThreads) {
  const Result r = hrssm("train --preset debug --task cartpole_swingup --threads 0 --steps 40 --logdir " + logdir_,
                         "OMP_NUM_THREADS=1");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find(", 1 threads ("), std::string::npos) << r.err;
}

TEST_F(RunSettingsTest, EvalProbeAndResumeUseTheRunsDistraction) {
  HRSSM_SKIP_WITHOUT_MEDIA();
  Result r = hrssm(train_args("--steps 120 --distraction video --distraction-source " + clip_));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(saved().get<std::string>("distraction.mode"), "video");
  EXPECT_EQ(saved().get<std::string>("distraction.source"), clip_);
  EXPECT_EQ(saved().get<int>("run.steps"), 120);
  EXPECT_NE(read_all(logdir_ + "/config.yaml").find("\ndistraction:\n  mode: video\n"), std::string::npos);

  // eval and probe read the run's settings: the clip, not the built-in generator.
  const std::string expected = "video(source=" + clip_;
  r = hrssm("eval --logdir " + logdir_ + " --episodes 1 --threads 1");
  ASSERT_EQ(r.code, 0) << r.err;
  nlohmann::json eval = nlohmann::json::parse(r.out);
  EXPECT_EQ(eval["distraction"].get<std::string>().rfind(expected, 0), 0u) << eval.dump();
  EXPECT_TRUE(eval["overrides"].empty()) << eval.dump();
  r = hrssm("probe --logdir " + logdir_ + " --threads 1");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(nlohmann::json::parse(r.out)["distraction"].get<std::string>().rfind(expected, 0), 0u) << r.out;

  // A flag given to eval overrides the run's setting, and the JSON says so.
  r = hrssm("eval --logdir " + logdir_ + " --episodes 1 --threads 1 --distraction none");
  ASSERT_EQ(r.code, 0) << r.err;
  eval = nlohmann::json::parse(r.out);
  EXPECT_EQ(eval["distraction"], "none");
  EXPECT_EQ(eval["overrides"]["distraction.eval_mode"]["run"], "\"\"") << eval.dump();
  EXPECT_EQ(eval["overrides"]["distraction.eval_mode"]["now"], "none") << eval.dump();

  // The same train command without the source flag resumes on the run's own clip; a longer
  // --steps is allowed (it only says how long the run goes on).
  r = hrssm(train_args("--steps 160"));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(saved().get<std::string>("distraction.source"), clip_);
  EXPECT_EQ(saved().get<int>("run.steps"), 160);
}

TEST_F(RunSettingsTest, ContradictingResumeIsRefusedUnlessOverridden) {
  HRSSM_SKIP_WITHOUT_MEDIA();
  ASSERT_EQ(hrssm(train_args("--steps 100 --distraction video --distraction-source " + clip_)).code, 0);
  const std::string before = read_all(logdir_ + "/config.yaml");

  Result r = hrssm(train_args("--steps 100 --distraction-source procedural --set rssm.deter=16"));
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("cannot resume"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("distraction.source: " + clip_ + " in " + logdir_ + "/config.yaml, procedural on the command line"),
            std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("rssm.deter: 32 in"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("--override-config"), std::string::npos) << r.err;
  EXPECT_EQ(read_all(logdir_ + "/config.yaml"), before);  // nothing changed

  r = hrssm(train_args("--steps 140 --distraction-source procedural --override-config"));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(saved().get<std::string>("distraction.source"), "procedural");
  EXPECT_EQ(saved().get<std::string>("distraction.mode"), "video");
}

TEST_F(RunSettingsTest, EveryFlagIsAConfigKeyInTheSavedConfig) {
  Result r = hrssm(train_args("--steps 120 --agent dreamerv3 --seed 5 --camera 0 --no-shadows --distraction camera "
                              "--difficulty medium --eval-distraction color_hard --set run.eval_every=1e9"));
  ASSERT_EQ(r.code, 0) << r.err;
  const Config c = saved();
  EXPECT_EQ(c.get<std::string>("agent"), "dreamerv3");
  EXPECT_EQ(c.get<int>("seed"), 5);
  EXPECT_EQ(c.get<int>("env.camera"), 0);
  EXPECT_FALSE(c.get<bool>("env.shadows"));
  EXPECT_EQ(c.get<std::string>("distraction.mode"), "camera");
  EXPECT_DOUBLE_EQ(c.get<double>("distraction.difficulty"), 0.2);
  EXPECT_EQ(c.get<std::string>("distraction.eval_mode"), "color_hard");
  EXPECT_EQ(c.get<int>("threads"), 1);
  EXPECT_EQ(c.get<std::string>("device"), "auto");
  EXPECT_EQ(c.get<int>("config_version"), Config::current_version());
}

TEST_F(RunSettingsTest, DefaultAgentIsTheConfigsDefault) {
  // No --agent: the YAML default (hrssm), the same the help text names.
  ASSERT_EQ(hrssm(train_args("--steps 120")).code, 0);
  EXPECT_EQ(saved().get<std::string>("agent"), config_default<std::string>("agent"));
  EXPECT_EQ(config_default<std::string>("agent"), "hrssm");
  const Result help = hrssm("train --help");
  EXPECT_NE(help.out.find("[config agent, default hrssm]"), std::string::npos) << help.out;
}

TEST_F(RunSettingsTest, RunOfConfigVersion1StillEvaluates) {
  // tests/cli/data/v1_run: a debug hrssm run on cartpole_balance (120 frames, 11 gradient steps)
  // written by hrssm before config_version existed (flat keys, retired keys, no distraction
  // source). That program's `eval --episodes 1 --threads 1` printed a return of 37.80506424838677.
  const fs::path run = dir_ / "v1_run";
  fs::copy(fs::path(HRSSM_SOURCE_DIR) / "tests" / "cli" / "data" / "v1_run", run);
  const std::string saved = read_all(run / "config.yaml");
  ASSERT_EQ(saved.find("config_version"), std::string::npos);
  ASSERT_NE(saved.find("\ndyn_cell: gru_layer_norm\n"), std::string::npos);
  const Result r = hrssm("eval --logdir " + run.string() + " --episodes 1 --threads 1");
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json eval = nlohmann::json::parse(r.out);
  EXPECT_EQ(eval["agent"], "hrssm");
  EXPECT_EQ(eval["task"], "cartpole_balance");
  EXPECT_EQ(eval["gradient_steps"], 11);
  EXPECT_EQ(eval["lengths"][0], 50);
  // Other CPUs' BLAS kernels may round differently; the same program on this machine matches to
  // the last digit.
  EXPECT_NEAR(eval["mean"].get<double>(), 37.80506424838677, 1e-3);
  EXPECT_EQ(read_all(run / "config.yaml"), saved);  // eval never rewrites a run's config
}

}  // namespace
}  // namespace hrssm
