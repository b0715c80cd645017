// `hrssm train --print-config` prints the config.yaml the command would train with and writes
// nothing: for a new run the presets, --set and flags; for a run that exists, its saved settings
// with the command line's resumable changes.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "common/config.h"
#include "common/run_dir.h"
#include "support/media.h"
#include "support/program.h"

namespace hrssm {
namespace {

namespace fs = std::filesystem;
using test_support::ProgramResult;
using test_support::read_all;

class PrintConfigTest : public test_support::ProgramTest {
 protected:
  Config load(const std::string& yaml) const {
    const fs::path p = dir_ / "printed.yaml";
    std::ofstream(p, std::ios::trunc) << yaml;
    return Config::from_yaml_file(p.string());
  }
};

TEST_F(PrintConfigTest, PrintsTheConfigATrainRunWritesAndCreatesNothing) {
  HRSSM_SKIP_WITHOUT_MEDIA();
  const fs::path logdir = dir_ / "run";
  const std::string args = "train --preset debug --task cartpole_balance --seed 3 --steps 120 --threads 1 --quiet "
                           "--set rssm.deter=48 --logdir " + logdir.string();
  ProgramResult r = hrssm(args + " --print-config");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_FALSE(fs::exists(logdir)) << "--print-config creates no logdir";
  const Config printed = load(r.out);
  EXPECT_EQ(printed.get<int64_t>("seed"), 3);
  EXPECT_EQ(printed.get<int>("rssm.deter"), 48);
  EXPECT_EQ(printed.get<int64_t>("run.steps"), 120);
  EXPECT_EQ(printed.get<std::string>("task"), "cartpole_balance");
  EXPECT_EQ(printed.to_yaml(), r.out) << "the output loads back as the same config";

  // The run writes exactly what was printed.
  r = hrssm(args);
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string saved = read_all(logdir / kRunConfigFile);
  r = hrssm(args + " --print-config");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.out, saved);

  // A resume prints the saved settings with its resumable change, and leaves the run as it was.
  r = hrssm("train --logdir " + logdir.string() + " --steps 240 --print-config");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(load(r.out).get<int64_t>("run.steps"), 240);
  EXPECT_EQ(load(r.out).get<int>("rssm.deter"), 48);
  EXPECT_EQ(read_all(logdir / kRunConfigFile), saved);

  // A contradiction is refused as train refuses it (exit code 2), and a bad key too.
  r = hrssm("train --logdir " + logdir.string() + " --set rssm.deter=64 --print-config");
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.err.find("rssm.deter"), std::string::npos) << r.err;
  r = hrssm("train --preset debug --set rssm.bogus=1 --logdir " + (dir_ / "other").string() + " --print-config");
  EXPECT_EQ(r.code, 2);
  EXPECT_FALSE(fs::exists(dir_ / "other"));
}

}  // namespace
}  // namespace hrssm
