// The experiment loop end to end: `hrssm sweep` trains a grid of debug runs, a rerun skips the
// finished ones, a bad grid is refused before anything starts, and `hrssm report` summarises
// the sweep. Also: one `hrssm train` per logdir.
#include <gtest/gtest.h>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include <filesystem>

#include "cli/program.h"
#include "common/file_lock.h"
#include "common/run_dir.h"
#include "support/media.h"

namespace hrssm {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using testing::read_file;

class ExperimentsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("hrssm_experiments_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  testing::ProgramResult hrssm(const std::string& args) const { return testing::run_program(args, dir_); }
  std::string sweep_args() const {
    return "sweep --agents hrssm,dreamerv3 --tasks cartpole_balance --seeds 0 --preset debug --steps 120 "
           "--set run.eval_every=60 --jobs 2 --threads 1 --progress-seconds 5 --out " +
           (dir_ / "sweep").string();
  }
  fs::path dir_;
};

TEST_F(ExperimentsTest, SweepTrainsTheGridResumesAndReports) {
  HRSSM_SKIP_WITHOUT_MEDIA();
  testing::ProgramResult r = hrssm(sweep_args() + " --dry-run");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("start    cartpole_balance-none-hrssm-s0"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("start    cartpole_balance-none-dreamerv3-s0"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(dir_ / "sweep")) << "a dry run writes nothing";

  r = hrssm(sweep_args());
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("sweep: 2/2 done, 0 running, 0 failed, 0 pending"), std::string::npos) << r.err;
  const json manifest = json::parse(read_file(dir_ / "sweep" / "sweep.json"));
  ASSERT_EQ(manifest["runs"].size(), 2u);
  for (const auto& run : manifest["runs"]) {
    EXPECT_EQ(run["status"], "done");
    EXPECT_EQ(run["steps"], 120);
    EXPECT_GE(run["frames"].get<int>(), 120);
    const fs::path logdir = dir_ / "sweep" / run["logdir"].get<std::string>();
    EXPECT_TRUE(fs::exists(logdir / kRunConfigFile));
    EXPECT_EQ(json::parse(read_file(logdir / kRunSweepRecordFile))["label"], run["agent"]);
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
  const json summary = json::parse(read_file(dir_ / "report" / "summary.json"));
  for (const char* agent : {"hrssm", "dreamerv3"}) {
    const json& a = summary["agents"][agent];
    EXPECT_EQ(a["runs"], 1) << summary.dump();
    // One run per task: every interval collapses onto the point.
    EXPECT_DOUBLE_EQ(a["iqm_ci"][0].get<double>(), a["iqm"].get<double>());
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
  testing::ProgramResult r = hrssm("sweep --agents hrssm,nope --tasks cartpole_balance" + out);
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
  const testing::ProgramResult r =
      hrssm("train --preset debug --task cartpole_balance --steps 60 --threads 1 --quiet --logdir " + logdir.string());
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("is in use by another hrssm train (pid " + std::to_string(::getpid()) + ")"),
            std::string::npos)
      << r.err;
  EXPECT_FALSE(fs::exists(logdir / kRunConfigFile));
}

}  // namespace
}  // namespace hrssm
