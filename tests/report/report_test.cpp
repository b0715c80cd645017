// The report over hand-made run folders: scores, aggregates, tables and files against values
// computed by hand.
#include "report/report.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "common/config.h"
#include "common/error.h"
#include "common/run_dir.h"
#include "report/run_data.h"
#include "support/media.h"

namespace hrssm::report {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

class ReportTest : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = fs::temp_directory_path() / ("hrssm_report_" + std::to_string(::getpid()) + "_" +
                                         ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(root_);
  }
  void TearDown() override { fs::remove_all(root_); }

  // A run folder with the given evals (frames, return) and a train_step_seconds per row.
  fs::path make_run(const std::string& name, const std::string& agent, int seed,
                    const std::vector<std::pair<double, double>>& evals, double step_seconds = 0.5,
                    const std::string& task = "cartpole_swingup", const std::string& distraction = "none") {
    const fs::path dir = root_ / "sweep" / "runs" / name;
    fs::create_directories(dir);
    Config::load({"debug"}, {"agent=" + agent, "task=" + task, "seed=" + std::to_string(seed),
                             "distraction.mode=" + distraction})
        .save_yaml((dir / kRunConfigFile).string());
    std::ofstream m(dir / kRunMetricsFile);
    for (const auto& [frames, ret] : evals)
      m << json{{"step", frames}, {"eval_return", ret}, {"train_step_seconds", step_seconds}, {"fps", 20.0}}.dump()
        << "\n";
    return dir;
  }
  fs::path root_;
};

TEST_F(ReportTest, MetricsOfAResumedRunKeepTheLaterProcessesRows) {
  const fs::path dir = make_run("a", "hrssm", 0, {{1000, 10}, {2000, 20}, {3000, 30}, {2000, 25}, {3000, 35}});
  const auto series = read_metrics(dir / kRunMetricsFile);
  const EvalRun& evals = series.at("eval_return");
  ASSERT_EQ(evals.size(), 3u);
  EXPECT_EQ(evals[1].frames, 2000);
  EXPECT_EQ(evals[1].value, 25);
  EXPECT_EQ(evals[2].value, 35);
}

TEST_F(ReportTest, LoadsRunsBelowAFolderSortedWithSweepLabels) {
  make_run("b", "hrssm", 1, {{1000, 1}});
  const fs::path a = make_run("a", "dreamerv3", 0, {{1000, 1}});
  std::ofstream(a / kRunSweepRecordFile) << R"({"label": "dreamerv3 rssm.deter=64"})";
  const auto runs = load_runs({root_ / "sweep"});
  ASSERT_EQ(runs.size(), 2u);
  EXPECT_EQ(runs[0].label, "dreamerv3 rssm.deter=64");
  EXPECT_EQ(runs[0].agent, "dreamerv3");
  EXPECT_EQ(runs[1].label, "hrssm");
  EXPECT_EQ(runs[1].seed, 1);
  EXPECT_THROW(load_runs({root_ / "nowhere"}), UsageError);
  fs::create_directories(root_ / "empty");
  EXPECT_THROW(load_runs({root_ / "empty"}), UsageError);
}

TEST_F(ReportTest, SummaryHoldsHandComputedScoresAndIntervals) {
  HRSSM_SKIP_WITHOUT_MEDIA();
  make_run("h0", "hrssm", 0, {{1000, 100}, {2000, 500}}, 0.4);
  make_run("h1", "hrssm", 1, {{1000, 300}, {2000, 700}}, 0.6);
  make_run("d0", "dreamerv3", 0, {{1000, 50}, {2000, 300}}, 1.0);
  make_run("d1", "dreamerv3", 1, {{1000, 60}, {2000, 400}}, 1.0);
  ReportOptions o;
  o.bootstrap.resamples = 500;
  const fs::path out = root_ / "report";
  const ReportResult r = write_report(load_runs({root_ / "sweep"}), o, out);
  EXPECT_EQ(r.runs, 4);
  EXPECT_EQ(r.groups, 2);

  const json s = json::parse(slurp(out / "summary.json"));
  const json& h = s["agents"]["hrssm"];
  EXPECT_EQ(h["runs"], 2);
  EXPECT_DOUBLE_EQ(h["mean"].get<double>(), 0.6);  // (500 + 700) / 2 / 1000
  EXPECT_DOUBLE_EQ(h["iqm"].get<double>(), 0.6);   // two scores: nothing trimmed
  EXPECT_DOUBLE_EQ(h["optimality_gap"].get<double>(), 0.4);
  EXPECT_DOUBLE_EQ(h["tasks"]["cartpole_swingup"]["mean"].get<double>(), 600.0);
  EXPECT_NEAR(h["tasks"]["cartpole_swingup"]["std"].get<double>(), 141.4213562, 1e-6);
  EXPECT_DOUBLE_EQ(h["seconds_per_gradient_step"].get<double>(), 0.5);
  // The interval of the mean covers the point and stays within the runs' range.
  EXPECT_LE(h["mean_ci"][0].get<double>(), 0.6);
  EXPECT_GE(h["mean_ci"][1].get<double>(), 0.6);
  EXPECT_GE(h["mean_ci"][0].get<double>(), 0.5);
  EXPECT_LE(h["mean_ci"][1].get<double>(), 0.7);
  EXPECT_DOUBLE_EQ(s["agents"]["dreamerv3"]["mean"].get<double>(), 0.35);
  EXPECT_EQ(s["tasks"]["cartpole_swingup"]["dreamerv3"]["n"], 2);
  // Every hrssm run beats every dreamerv3 run: P = 1 in every resample (dreamerv3 is the default
  // baseline).
  ASSERT_EQ(s["probability_of_improvement"].size(), 1u);
  EXPECT_EQ(s["probability_of_improvement"][0]["x"], "hrssm");
  EXPECT_DOUBLE_EQ(s["probability_of_improvement"][0]["probability"].get<double>(), 1.0);
  EXPECT_DOUBLE_EQ(s["probability_of_improvement"][0]["probability_ci"][0].get<double>(), 1.0);
  EXPECT_EQ(s["bootstrap"]["resamples"], 500);

  const std::string md = slurp(out / "tables.md");
  EXPECT_NE(md.find("| cartpole_swingup | 350.0 ± 70.7 (2) | 600.0 ± 141.4 (2) |"), std::string::npos) << md;
  EXPECT_NE(slurp(out / "tables.tex").find("600.0 $\\pm$ 141.4 (2)"), std::string::npos);
  EXPECT_NE(slurp(out / "tables.csv").find("cartpole_swingup,350,70.71067811865476,2,600,141.4213562373095,2"),
            std::string::npos)
      << slurp(out / "tables.csv");
  for (const char* f : {"curves_cartpole_swingup.png", "curves_cartpole_swingup.svg", "wallclock.png",
                        "wallclock.svg", "index.html", "aggregates.csv", "wallclock.csv"})
    EXPECT_TRUE(fs::exists(out / f)) << f;
  EXPECT_EQ(slurp(out / "curves_cartpole_swingup.png").substr(1, 3), "PNG");
  const std::string html = slurp(out / "index.html");
  EXPECT_NE(html.find("<img src=\"curves_cartpole_swingup.svg\""), std::string::npos);
  EXPECT_NE(html.find("0.600 ["), std::string::npos);  // the hrssm mean with its interval
}

TEST_F(ReportTest, AFrameBudgetScoresEachRunAtItsLastEvalBelowIt) {
  HRSSM_SKIP_WITHOUT_MEDIA();
  make_run("h0", "hrssm", 0, {{1000, 100}, {2000, 500}});
  make_run("h1", "hrssm", 1, {{1500, 300}, {2500, 700}});
  make_run("late", "hrssm", 2, {{5000, 900}});   // no eval at or below the budget
  make_run("short", "hrssm", 3, {{1000, 999}});  // has not trained to the budget yet
  ReportOptions o;
  o.at = 1800;
  o.bootstrap.resamples = 100;
  const fs::path out = root_ / "report";
  const ReportResult r = write_report(load_runs({root_ / "sweep"}), o, out);
  EXPECT_EQ(r.runs, 2);
  EXPECT_EQ(r.skipped, 2);
  const json s = json::parse(slurp(out / "summary.json"));
  EXPECT_DOUBLE_EQ(s["agents"]["hrssm"]["mean"].get<double>(), 0.2);  // (100 + 300) / 2 / 1000
  ASSERT_EQ(s["skipped"].size(), 2u);
  EXPECT_NE(s["skipped"].dump().find("its last eval is at 1000 frames, before the budget"), std::string::npos);
  EXPECT_EQ(s["at_frames"], 1800.0);
  o.at = 500;
  EXPECT_THROW(write_report(load_runs({root_ / "sweep"}), o, out), UsageError);
}

TEST_F(ReportTest, SeveralDistractionsAreSeparateGroupsComparedWithinTheirSetting) {
  HRSSM_SKIP_WITHOUT_MEDIA();
  make_run("hn", "hrssm", 0, {{1000, 400}});
  make_run("dn", "dreamerv3", 0, {{1000, 500}});
  make_run("hv", "hrssm", 0, {{1000, 300}}, 0.5, "cartpole_swingup", "video");
  make_run("dv", "dreamerv3", 0, {{1000, 100}}, 0.5, "cartpole_swingup", "video");
  ReportOptions o;
  o.bootstrap.resamples = 50;
  const fs::path out = root_ / "report";
  write_report(load_runs({root_ / "sweep"}), o, out);
  const json s = json::parse(slurp(out / "summary.json"));
  EXPECT_TRUE(s["agents"].contains("hrssm (video)"));
  EXPECT_EQ(s["agents"]["hrssm (video)"]["distraction"], "video");
  ASSERT_EQ(s["probability_of_improvement"].size(), 2u);
  for (const auto& p : s["probability_of_improvement"]) {
    if (p["x"] == "hrssm (none)") {
      EXPECT_EQ(p["probability"], 0.0);
    }
    if (p["x"] == "hrssm (video)") {
      EXPECT_EQ(p["probability"], 1.0);
    }
  }
  o.baseline = "nobody";
  EXPECT_THROW(write_report(load_runs({root_ / "sweep"}), o, out), UsageError);
}

}  // namespace
}  // namespace hrssm::report
