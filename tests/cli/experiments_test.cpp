// The experiment loop end to end: `hrssm sweep` trains a grid of debug runs, a rerun skips the
// finished ones, a bad grid is refused before anything starts, and `hrssm report` summarises
// the sweep. Also: one `hrssm train` per logdir.
#include <gtest/gtest.h>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "common/file_lock.h"
#include "common/run_dir.h"
#include "support/media.h"
#include "support/program.h"

namespace hrssm {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using test_support::ProgramResult;
using test_support::read_all;

class ExperimentsTest : public test_support::ProgramTest {
 protected:
  std::string sweep_args() const {
    return "sweep --agents hrssm,dreamerv3 --tasks cartpole_balance --seeds 0 --preset debug --steps 120 "
           "--set run.eval_every=60 --jobs 2 --threads 1 --progress-seconds 5 --out " +
           (dir_ / "sweep").string();
  }
};

TEST_F(ExperimentsTest, SweepTrainsTheGridResumesAndReports) {
  HRSSM_SKIP_WITHOUT_MEDIA();
  ProgramResult r = hrssm(sweep_args() + " --dry-run");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("start    cartpole_balance-none-hrssm-s0"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("start    cartpole_balance-none-dreamerv3-s0"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(dir_ / "sweep")) << "a dry run writes nothing";

  r = hrssm(sweep_args());
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("sweep: 2/2 done, 0 running, 0 failed, 0 pending"), std::string::npos) << r.err;
  const json manifest = json::parse(read_all(dir_ / "sweep" / "sweep.json"));
  ASSERT_EQ(manifest["runs"].size(), 2u);
  for (const auto& run : manifest["runs"]) {
    EXPECT_EQ(run["status"], "done");
    EXPECT_EQ(run["steps"], 120);
    EXPECT_GE(run["frames"].get<int>(), 120);
    const fs::path logdir = dir_ / "sweep" / run["logdir"].get<std::string>();
    EXPECT_TRUE(fs::exists(logdir / kRunConfigFile));
    EXPECT_EQ(json::parse(read_all(logdir / kRunSweepRecordFile))["label"], run["agent"]);
  }

  // The same command again: nothing left to run.
  r = hrssm(sweep_args());
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("2 runs in"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find(", 0 to run"), std::string::npos) << r.err;

  r = hrssm("report " + (dir_ / "sweep").string() + " --out " + (dir_ / "report").string() + " --resamples 200");
  ASSERT_EQ(r.code, 0) << r.err;
  const json out = json::parse(r.out);
  EXPECT_EQ(out["runs"], 2);
  const json summary = json::parse(read_all(dir_ / "report" / "summary.json"));
  for (const char* agent : {"hrssm", "dreamerv3"}) {
    const json& a = summary["agents"][agent];
    EXPECT_EQ(a["runs"], 1) << summary.dump();
    // One run per task: too few for an interval.
    EXPECT_TRUE(a["iqm_ci"].is_null()) << summary.dump();
    EXPECT_GT(a["seconds_per_gradient_step"].get<double>(), 0.0);
    const double raw = a["tasks"]["cartpole_balance"]["mean"].get<double>();
    EXPECT_DOUBLE_EQ(a["mean"].get<double>(), raw / 1000.0);
  }
  EXPECT_EQ(summary["probability_of_improvement"][0]["y"], "dreamerv3");
  for (const char* f : {"index.html", "curves_cartpole_balance.png", "curves_cartpole_balance.svg", "tables.md"})
    EXPECT_TRUE(fs::exists(dir_ / "report" / f)) << f;
}

TEST_F(ExperimentsTest, ABadGridIsRefusedBeforeAnyRunStarts) {
  const std::string out = " --out " + (dir_ / "bad").string();
  ProgramResult r = hrssm("sweep --agents hrssm,nope --tasks cartpole_balance" + out);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("unknown agent 'nope'"), std::string::npos) << r.err;
  r = hrssm("sweep --agents hrssm --tasks cartpole_balance --set rssm.bogus=1" + out);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("rssm.bogus"), std::string::npos) << r.err;
  r = hrssm("sweep --agents hrssm --tasks no_such_task" + out);
  EXPECT_EQ(r.code, 2) << r.err;
  r = hrssm("sweep --agents hrssm --tasks cartpole_balance --seeds 0,0" + out);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("twice"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir_ / "bad"));
  r = hrssm("report " + (dir_ / "nothing").string() + " --out " + (dir_ / "r").string());
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("no such run or sweep folder"), std::string::npos) << r.err;
}

TEST_F(ExperimentsTest, ALogdirInUseIsRefused) {
  const fs::path logdir = dir_ / "busy";
  fs::create_directories(logdir);
  const auto lock = FileLock::try_acquire((logdir / kRunLockFile).string());
  ASSERT_TRUE(lock);
  const ProgramResult r =
      hrssm("train --preset debug --task cartpole_balance --steps 60 --threads 1 --quiet --logdir " + logdir.string());
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("is in use by another hrssm train (pid " + std::to_string(::getpid()) + ")"),
            std::string::npos)
      << r.err;
  EXPECT_FALSE(fs::exists(logdir / kRunConfigFile));
}

// A sweep file's evals run after each run's training, one JSON each; a rerun runs only the
// missing ones and does not train again.
TEST_F(ExperimentsTest, SweepFileEvaluatesEveryFinishedRunOnce) {
  HRSSM_SKIP_WITHOUT_MEDIA();
  const fs::path file = dir_ / "grid.yaml";
  ::setenv("HRSSM_TEST_EVAL_MODE", "color_hard", 1);
  std::ofstream(file) << "agents: [hrssm]\ntasks: [cartpole_balance]\npreset: debug\nsteps: 120\njobs: 1\nthreads: 1\n"
                         "set: {run.eval_every: 60}\n"
                         "evals:\n"
                         "  - {name: clean, distraction: none, episodes: 2}\n"
                         "  - {name: colours, distraction: \"${HRSSM_TEST_EVAL_MODE}\", episodes: 1}\n";
  const std::string args = "sweep --file " + file.string() + " --progress-seconds 5 --out " + (dir_ / "sw").string();
  ProgramResult r = hrssm(args + " --dry-run");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("then hrssm eval --episodes 2 --distraction none"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("--out " + (dir_ / "sw" / "runs" / "cartpole_balance-none-hrssm-s0" / "evals" / "colours.json").string()),
            std::string::npos)
      << r.out;

  r = hrssm(args);
  ASSERT_EQ(r.code, 0) << r.err;
  const fs::path logdir = dir_ / "sw" / "runs" / "cartpole_balance-none-hrssm-s0";
  const json clean = json::parse(read_all(logdir / "evals" / "clean.json"));
  EXPECT_EQ(clean["episodes"], 2);
  EXPECT_EQ(clean["returns"].size(), 2u);
  EXPECT_EQ(clean["frames"], 120);
  EXPECT_EQ(clean["distraction"], "none");
  const json colours = json::parse(read_all(logdir / "evals" / "colours.json"));
  EXPECT_EQ(colours["episodes"], 1);
  EXPECT_NE(colours["distraction"].get<std::string>().find("color_hard"), std::string::npos) << colours.dump();

  // Only the missing evaluation runs again.
  const std::string metrics = read_all(logdir / kRunMetricsFile);
  fs::remove(logdir / "evals" / "colours.json");
  const auto clean_time = fs::last_write_time(logdir / "evals" / "clean.json");
  r = hrssm(args);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find(", 1 to run"), std::string::npos) << r.err;
  EXPECT_TRUE(fs::exists(logdir / "evals" / "colours.json"));
  EXPECT_EQ(fs::last_write_time(logdir / "evals" / "clean.json"), clean_time);
  EXPECT_EQ(read_all(logdir / kRunMetricsFile), metrics) << "a finished run is not trained again";
  ::unsetenv("HRSSM_TEST_EVAL_MODE");
}

// Every protocol under experiments/ plans its grid (with its media named by environment
// variables), and refuses to start while a variable it names is unset.
TEST_F(ExperimentsTest, ProtocolFilesPlanTheirGrids) {
  const fs::path videos = dir_ / "videos", photos = dir_ / "photos";
  fs::create_directories(videos);
  fs::create_directories(photos);
  const std::map<std::string, int> runs = {{"cpu-distracted", 20}, {"cpu-pilot", 8}, {"paper-distracted-dmc", 72},
                                           {"paper-dmcgb", 90},    {"paper-maniskill", 24}, {"paper-ablations", 27}};
  for (const auto& [name, count] : runs) {
    const std::string file = std::string(HRSSM_SOURCE_DIR) + "/experiments/" + name + ".yaml";
    for (const char* var : {"HRSSM_TRAIN_VIDEOS", "HRSSM_EVAL_VIDEOS", "HRSSM_DMCGB_VIDEOS"}) ::setenv(var, videos.c_str(), 1);
    ::setenv("HRSSM_PHOTOS", photos.c_str(), 1);
    const std::string args = "sweep --file " + file + " --dry-run --out " + (dir_ / name).string();
    ProgramResult r = hrssm(args);
    ASSERT_EQ(r.code, 0) << name << ": " << r.err;
    int planned = 0;
    std::istringstream lines(r.out);
    for (std::string line; std::getline(lines, line);) planned += line.rfind("start ", 0) == 0;
    EXPECT_EQ(planned, count) << name << ":\n" << r.out;
    EXPECT_FALSE(fs::exists(dir_ / name)) << "a dry run writes nothing";
    for (const char* var : {"HRSSM_TRAIN_VIDEOS", "HRSSM_EVAL_VIDEOS", "HRSSM_DMCGB_VIDEOS", "HRSSM_PHOTOS"}) ::unsetenv(var);
    r = hrssm(args);
    EXPECT_EQ(r.code, 2) << name;
    EXPECT_NE(r.err.find("which is not set: export HRSSM_"), std::string::npos) << name << ": " << r.err;
  }
  // The CPU protocol evaluates each run on the four settings of the appendix.
  ::setenv("HRSSM_TRAIN_VIDEOS", videos.c_str(), 1);
  ::setenv("HRSSM_EVAL_VIDEOS", (dir_ / "held-out").c_str(), 1);
  ProgramResult r =
      hrssm("sweep --file " + std::string(HRSSM_SOURCE_DIR) + "/experiments/cpu-distracted.yaml --dry-run --out " +
            (dir_ / "x").string());
  ASSERT_EQ(r.code, 0) << r.err;
  for (const char* eval : {"video-unseen.json", "none.json", "color_hard.json", "video_hard.json"})
    EXPECT_NE(r.out.find(eval), std::string::npos) << eval;
  EXPECT_NE(r.out.find("--eval-distraction-source " + (dir_ / "held-out").string()), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("--distraction-source " + videos.string()), std::string::npos) << r.out;
  ::unsetenv("HRSSM_TRAIN_VIDEOS");
  ::unsetenv("HRSSM_EVAL_VIDEOS");
}

// The bfloat16 protocol needs no media: both precisions of each seed, one run each.
TEST_F(ExperimentsTest, Bf16ProtocolRunsEachSeedInBothPrecisions) {
  const ProgramResult r = hrssm("sweep --file " + std::string(HRSSM_SOURCE_DIR) + "/experiments/cpu-bf16.yaml --dry-run --out " +
                                (dir_ / "bf16").string());
  ASSERT_EQ(r.code, 0) << r.err;
  std::map<std::string, int> per_precision;
  std::istringstream lines(r.out);
  for (std::string line; std::getline(lines, line);) {
    if (line.find("hrssm train ") == std::string::npos) continue;  // each run's command line
    EXPECT_NE(line.find("--task cartpole_swingup --seed"), std::string::npos) << line;
    EXPECT_NE(line.find("--distraction none --preset small --steps 5e4"), std::string::npos) << line;
    for (const char* p : {"--set precision=32 ", "--set precision=bf16 "}) per_precision[p] += line.find(p) != std::string::npos;
  }
  EXPECT_EQ(per_precision["--set precision=32 "], 2) << r.out;
  EXPECT_EQ(per_precision["--set precision=bf16 "], 2) << r.out;
  EXPECT_FALSE(fs::exists(dir_ / "bf16")) << "a dry run writes nothing";
}

}  // namespace
}  // namespace hrssm
