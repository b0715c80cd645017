// `hrssm report` as a program: the same runs give byte-identical report folders, the options
// reach the report, and bad options are usage errors that write nothing.
#include <gtest/gtest.h>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <filesystem>
#include <fstream>

#include "common/config.h"
#include "common/run_dir.h"
#include "support/media.h"
#include "support/program.h"

namespace hrssm {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using test_support::ProgramResult;
using test_support::read_all;

class ReportCommand : public test_support::ProgramTest {
 protected:
  void SetUp() override {
    for (int seed = 0; seed < 3; ++seed) {
      make_run("hrssm", seed, 300.0 + 100 * seed);
      make_run("dreamerv3", seed, 200.0 + 50 * seed);
    }
  }

  // A run with evals at 1000 and 2000 frames (the second returning `final_return`).
  void make_run(const std::string& agent, int seed, double final_return) const {
    const fs::path run = dir_ / "runs" / (agent + "-s" + std::to_string(seed));
    fs::create_directories(run);
    Config::load({"debug"}, {"agent=" + agent, "task=cartpole_swingup", "seed=" + std::to_string(seed)})
        .save_yaml((run / kRunConfigFile).string());
    std::ofstream m(run / kRunMetricsFile);
    m << json{{"step", 1000}, {"eval_return", final_return / 2}, {"gradient_steps", 0}}.dump() << "\n"
      << json{{"step", 2000}, {"eval_return", final_return}, {"gradient_steps", 250}, {"train_step_seconds", 0.2}}.dump()
      << "\n";
  }

  std::vector<std::string> files_in(const fs::path& folder) const {
    std::vector<std::string> names;
    for (const auto& e : fs::directory_iterator(folder)) names.push_back(e.path().filename().string());
    std::sort(names.begin(), names.end());
    return names;
  }
};

TEST_F(ReportCommand, TwoRunsOfTheSameCommandWriteByteIdenticalFiles) {
  HRSSM_SKIP_WITHOUT_MEDIA();
  for (const char* out : {"one", "two"}) {
    const ProgramResult r = hrssm("report runs --out " + std::string(out) + " --at 1e3,2e3 --resamples 2000");
    ASSERT_EQ(r.code, 0) << r.err;
  }
  const auto one = files_in(dir_ / "one");
  ASSERT_EQ(one, files_in(dir_ / "two"));
  EXPECT_GE(one.size(), 25u);
  for (const auto& f : one) EXPECT_TRUE(read_all(dir_ / "one" / f) == read_all(dir_ / "two" / f)) << f;
}

TEST_F(ReportCommand, OptionsReachTheReport) {
  HRSSM_SKIP_WITHOUT_MEDIA();
  const ProgramResult r =
      hrssm("report runs --out R --at 1000,2000 --resamples 500 --score-range dmc_cartpole_swingup=100:600 "
            "--band se --x-axis gradient_steps --baseline dreamerv3");
  ASSERT_EQ(r.code, 0) << r.err;
  const json out = json::parse(r.out);
  EXPECT_EQ(out["runs"], 6);
  const json s = json::parse(read_all(dir_ / "R" / "summary.json"));
  EXPECT_EQ(s["budgets"].size(), 2u);
  EXPECT_EQ(s["bootstrap"]["resamples"], 500);
  EXPECT_EQ(s["band"], "standard_error");
  EXPECT_EQ(s["x_axis"], "gradient_steps");
  EXPECT_EQ(s["normalisation"]["per_task"]["cartpole_swingup"]["high"], 600.0);  // the canonical name
  // hrssm at 2000: 300 400 500, normalised (x - 100) / 500: mean 0.6.
  EXPECT_DOUBLE_EQ(s["agents"]["hrssm"]["mean"].get<double>(), 0.6);
  EXPECT_TRUE(s["agents"]["hrssm"]["mean_ci"].is_array());
  // Every file index.html names is there.
  const std::string html = read_all(dir_ / "R" / "index.html");
  for (const std::string attr : {"src=\"", "href=\""})
    for (auto at = html.find(attr); at != std::string::npos; at = html.find(attr, at + 1)) {
      const auto start = at + attr.size();
      const std::string link = html.substr(start, html.find('"', start) - start);
      EXPECT_TRUE(fs::is_regular_file(dir_ / "R" / link)) << link;
    }
  // The default: rliable's 50000 resamples.
  ASSERT_EQ(hrssm("report runs --out D").code, 0);
  EXPECT_EQ(json::parse(read_all(dir_ / "D" / "summary.json"))["bootstrap"]["resamples"], 50000);
}

TEST_F(ReportCommand, BadOptionsAreUsageErrorsThatWriteNothing) {
  const std::pair<const char*, const char*> cases[] = {
      {"--at 1e5,abc", "'abc' is not a number"},
      {"--at 1000,1000", "listed twice"},
      {"--score-range cartpole_swingup", "TASK=LOW:HIGH"},
      {"--score-range cartpole_swingup=5:1", "HIGH must be above LOW"},
      {"--score-range no_such_task=0:1", "no_such_task"},
      {"--band wide", "--band"},
      {"--x-axis seconds", "--x-axis"},
      {"--at 1e9", "no run can be scored at 1000000000 frames"},
  };
  for (const auto& [args, message] : cases) {
    const ProgramResult r = hrssm("report runs --out R " + std::string(args));
    EXPECT_EQ(r.code, 2) << args << ": " << r.err;
    EXPECT_NE(r.err.find(message), std::string::npos) << args << ": " << r.err;
    EXPECT_FALSE(fs::exists(dir_ / "R")) << args;
  }
}

}  // namespace
}  // namespace hrssm
