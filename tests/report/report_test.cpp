// The report over hand-made run folders: scores, aggregates, tables and files against values
// computed by hand.
#include "report/report.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "common/config.h"
#include "common/error.h"
#include "common/run_dir.h"
#include "report/run_data.h"
#include "report/stats.h"
#include "support/media.h"
#include "support/scratch_files.h"

namespace hrssm::report {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

using test_support::read_all;

class ReportTest : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = fs::temp_directory_path() / ("hrssm_report_" + std::to_string(::getpid()) + "_" +
                                         ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(root_);
  }
  void TearDown() override { fs::remove_all(root_); }

  // A run folder with the given evals (frames, return), each row with gradient_steps = frames / 4
  // and (when step_seconds > 0) a train_step_seconds.
  fs::path make_run(const std::string& name, const std::string& agent, int seed,
                    const std::vector<std::pair<double, double>>& evals, double step_seconds = 0.5,
                    const std::string& task = "cartpole_swingup", const std::string& distraction = "none") {
    const fs::path dir = root_ / "sweep" / "runs" / name;
    fs::create_directories(dir);
    Config::load({"debug"}, {"agent=" + agent, "task=" + task, "seed=" + std::to_string(seed),
                             "distraction.mode=" + distraction})
        .save_yaml((dir / kRunConfigFile).string());
    std::ofstream m(dir / kRunMetricsFile);
    for (const auto& [frames, ret] : evals) {
      json row{{"step", frames}, {"eval_return", ret}, {"gradient_steps", frames / 4}, {"fps", 20.0}};
      if (step_seconds > 0) row["train_step_seconds"] = step_seconds;
      m << row.dump() << "\n";
    }
    return dir;
  }

  // What `hrssm eval --out <run>/evals/<name>.json` writes.
  static void write_eval(const fs::path& run, const std::string& name, double mean, const std::string& distraction,
                         double frames = 2000) {
    fs::create_directories(run / "evals");
    std::ofstream(run / "evals" / (name + ".json"))
        << json{{"episodes", 5}, {"mean", mean}, {"std", 3.0}, {"returns", {mean, mean}}, {"lengths", {1000, 1000}},
                {"logdir", run.string()}, {"agent", "hrssm"}, {"task", "cartpole_swingup"},
                {"distraction", distraction}, {"overrides", json::array()}, {"frames", frames}, {"gradient_steps", 500}}
               .dump();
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

TEST_F(ReportTest, SummaryHoldsHandComputedScoresAndSaysWhyTwoRunsHaveNoInterval) {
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

  const json s = json::parse(read_all(out / "summary.json"));
  const json& h = s["agents"]["hrssm"];
  EXPECT_EQ(h["runs"], 2);
  EXPECT_DOUBLE_EQ(h["mean"].get<double>(), 0.6);  // (500 + 700) / 2 / 1000
  EXPECT_DOUBLE_EQ(h["iqm"].get<double>(), 0.6);   // two scores: nothing trimmed
  EXPECT_DOUBLE_EQ(h["optimality_gap"].get<double>(), 0.4);
  EXPECT_DOUBLE_EQ(h["tasks"]["cartpole_swingup"]["mean"].get<double>(), 600.0);
  EXPECT_NEAR(h["tasks"]["cartpole_swingup"]["std"].get<double>(), 141.4213562, 1e-6);
  EXPECT_DOUBLE_EQ(h["seconds_per_gradient_step"].get<double>(), 0.5);
  // Two runs: no interval, and the summary says how many runs there were.
  EXPECT_TRUE(h["mean_ci"].is_null());
  EXPECT_EQ(h["fewest_runs"], 2);
  EXPECT_EQ(s["bootstrap"]["min_runs_for_interval"], 3);
  EXPECT_DOUBLE_EQ(s["agents"]["dreamerv3"]["mean"].get<double>(), 0.35);
  EXPECT_EQ(s["tasks"]["cartpole_swingup"]["dreamerv3"]["n"], 2);
  // Every hrssm run beats every dreamerv3 run: P = 1, from 2 against 2 runs, flagged.
  ASSERT_EQ(s["probability_of_improvement"].size(), 1u);
  const json& p = s["probability_of_improvement"][0];
  EXPECT_EQ(p["x"], "hrssm");
  EXPECT_DOUBLE_EQ(p["probability"].get<double>(), 1.0);
  EXPECT_TRUE(p["probability_ci"].is_null());
  EXPECT_EQ(p["caution"], "2 vs 2 runs: too few for an interval (needs 3)");
  EXPECT_EQ(s["bootstrap"]["resamples"], 500);

  const std::string md = read_all(out / "tables.md");
  EXPECT_NE(md.find("| cartpole_swingup | 350.0 ± 70.7 (2) | 600.0 ± 141.4 (2) |"), std::string::npos) << md;
  EXPECT_NE(md.find("| hrssm | 0.600 (no CI: 2 runs) |"), std::string::npos) << md;
  EXPECT_NE(md.find("| hrssm | dreamerv3 | 1.000 (no CI: 2 runs) | cartpole_swingup | 2 vs 2 runs: too few"),
            std::string::npos) << md;
  EXPECT_NE(read_all(out / "tables.tex").find("600.0 $\\pm$ 141.4 (2)"), std::string::npos);
  EXPECT_NE(read_all(out / "tables.csv").find("last,cartpole_swingup,350,70.71067811865476,2,600,141.4213562373095,2"),
            std::string::npos)
      << read_all(out / "tables.csv");
  for (const char* f : {"curves_cartpole_swingup.png", "curves_cartpole_swingup.svg", "curves_cartpole_swingup.csv",
                        "wallclock.png", "wallclock.svg", "index.html", "aggregates.csv", "wallclock.csv",
                        "scores.csv", "improvement.csv", "sample_efficiency.png", "aggregates_last.svg",
                        "profiles_last.png", "improvement_last.svg"})
    EXPECT_TRUE(fs::exists(out / f)) << f;
  EXPECT_FALSE(fs::exists(out / "curves.png"));  // one task: no grid
  EXPECT_FALSE(fs::exists(out / "generalization.md"));  // no run has evals/*.json
  EXPECT_EQ(read_all(out / "curves_cartpole_swingup.png").substr(1, 3), "PNG");
  const std::string html = read_all(out / "index.html");
  EXPECT_NE(html.find("<img src=\"curves_cartpole_swingup.svg\""), std::string::npos);
  EXPECT_NE(html.find("0.600 (no CI: 2 runs)"), std::string::npos);
  EXPECT_NE(html.find("2 vs 2 runs: too few for an interval"), std::string::npos);
}

TEST_F(ReportTest, ThreeRunsPerTaskGiveIntervalsAroundThePoint) {
  HRSSM_SKIP_WITHOUT_MEDIA();
  for (int seed = 0; seed < 3; ++seed) {
    make_run("h" + std::to_string(seed), "hrssm", seed, {{1000, 400.0 + 100 * seed}});
    make_run("d" + std::to_string(seed), "dreamerv3", seed, {{1000, 350.0 + 100 * seed}});
  }
  ReportOptions o;
  o.bootstrap.resamples = 20000;
  const fs::path out = root_ / "report";
  write_report(load_runs({root_ / "sweep"}), o, out);
  const json s = json::parse(read_all(out / "summary.json"));
  const json& h = s["agents"]["hrssm"];
  EXPECT_DOUBLE_EQ(h["mean"].get<double>(), 0.5);
  ASSERT_TRUE(h["mean_ci"].is_array());
  // Resampled means of 0.4 0.5 0.6: all 0.4 (or all 0.6) has probability 1/27 > 2.5%.
  EXPECT_DOUBLE_EQ(h["mean_ci"][0].get<double>(), 0.4);
  EXPECT_DOUBLE_EQ(h["mean_ci"][1].get<double>(), 0.6);
  const json& p = s["probability_of_improvement"][0];
  // hrssm 400 500 600 against 350 450 550: 6 of 9 pairs won.
  EXPECT_NEAR(p["probability"].get<double>(), 6.0 / 9.0, 1e-12);
  ASSERT_TRUE(p["probability_ci"].is_array());
  EXPECT_LT(p["probability_ci"][0].get<double>(), p["probability"].get<double>());
  EXPECT_EQ(p["caution"], "");
}

TEST_F(ReportTest, AFrameBudgetScoresEachRunAtItsLastEvalBelowIt) {
  HRSSM_SKIP_WITHOUT_MEDIA();
  make_run("h0", "hrssm", 0, {{1000, 100}, {2000, 500}});
  make_run("h1", "hrssm", 1, {{1500, 300}, {2500, 700}});
  make_run("late", "hrssm", 2, {{5000, 900}});   // no eval at or below the budget
  make_run("short", "hrssm", 3, {{1000, 999}});  // has not trained to the budget yet
  ReportOptions o;
  o.budgets = {1800.0};
  o.bootstrap.resamples = 100;
  const fs::path out = root_ / "report";
  const ReportResult r = write_report(load_runs({root_ / "sweep"}), o, out);
  EXPECT_EQ(r.runs, 2);
  EXPECT_EQ(r.skipped, 2);
  EXPECT_TRUE(fs::exists(out / "aggregates_at1800.png"));
  const json s = json::parse(read_all(out / "summary.json"));
  EXPECT_DOUBLE_EQ(s["agents"]["hrssm"]["mean"].get<double>(), 0.2);  // (100 + 300) / 2 / 1000
  ASSERT_EQ(s["skipped"].size(), 2u);
  EXPECT_NE(s["skipped"].dump().find("its last eval is at 1000 frames, before the budget"), std::string::npos);
  EXPECT_EQ(s["at_frames"], 1800.0);
  o.budgets = {500.0};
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
  const json s = json::parse(read_all(out / "summary.json"));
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

// CSV rows split at commas (the test's names have none), keyed by header.
std::vector<std::map<std::string, std::string>> read_csv(const fs::path& p) {
  std::istringstream in(read_all(p));
  std::vector<std::string> header;
  std::vector<std::map<std::string, std::string>> rows;
  for (std::string line; std::getline(in, line);) {
    std::vector<std::string> fields;
    std::stringstream ls(line);
    for (std::string f; std::getline(ls, f, ',');) fields.push_back(f);
    if (line.back() == ',') fields.push_back("");
    if (header.empty()) {
      header = fields;
      continue;
    }
    std::map<std::string, std::string> row;
    for (std::size_t i = 0; i < header.size(); ++i) row[header[i]] = i < fields.size() ? fields[i] : "";
    rows.push_back(row);
  }
  return rows;
}

TEST_F(ReportTest, SeveralBudgetsAreScoredSeparatelyAndTheExportedCsvsGiveTheSummaryBack) {
  HRSSM_SKIP_WITHOUT_MEDIA();
  for (int seed = 0; seed < 3; ++seed)
    for (const std::string task : {"cartpole_swingup", "walker_walk"}) {
      const std::string s = std::to_string(seed);
      make_run(task + "h" + s, "hrssm", seed, {{1000, 100.0 + 50 * seed}, {2000, 500.0 + 90 * seed}}, 0.5, task);
      make_run(task + "d" + s, "dreamerv3", seed, {{1000, 80.0 + 30 * seed}, {2000, 300.0 + 120 * seed}}, 0.5, task);
    }
  ReportOptions o;
  o.budgets = {1000.0, 2000.0};
  o.bootstrap.resamples = 300;
  const fs::path out = root_ / "report";
  write_report(load_runs({root_ / "sweep"}), o, out);
  const json summary = json::parse(read_all(out / "summary.json"));
  ASSERT_EQ(summary["budgets"].size(), 2u);
  EXPECT_EQ(summary["at_frames"], 2000.0);  // the top level: the largest budget
  EXPECT_EQ(summary["budgets"][0]["at_frames"], 1000.0);
  for (const char* f : {"aggregates_at1000.svg", "aggregates_at2000.svg", "profiles_at1000.png", "improvement_at2000.png",
                        "curves.png", "curves.svg", "curves_walker_walk.csv"})
    EXPECT_TRUE(fs::exists(out / f)) << f;

  // scores.csv read back: every aggregate of every budget and group, recomputed from it.
  std::map<std::string, std::map<std::string, std::map<std::string, std::vector<double>>>> scores;  // budget group task
  std::map<std::string, double> raw_by_run;  // at 2000
  for (const auto& row : read_csv(out / "scores.csv")) {
    scores[row.at("budget")][row.at("group")][row.at("task")].push_back(std::stod(row.at("score")));
    if (row.at("budget") == "at2000") raw_by_run[row.at("run")] = std::stod(row.at("raw_return"));
    EXPECT_DOUBLE_EQ(std::stod(row.at("gradient_steps")), std::stod(row.at("frames")) / 4);
  }
  ASSERT_EQ(scores.size(), 2u);
  for (std::size_t b = 0; b < 2; ++b) {
    const json& budget = summary["budgets"][b];
    const std::string tag = b == 0 ? "at1000" : "at2000";
    for (const char* group : {"hrssm", "dreamerv3"}) {
      ScoreMatrix m;
      for (const auto& [task, values] : scores[tag][group]) m.push_back(values);
      ASSERT_EQ(m.size(), 2u);
      const json& a = budget["agents"][group];
      EXPECT_EQ(a["mean"].get<double>(), mean(m)) << tag << group;
      EXPECT_EQ(a["median"].get<double>(), median(m));
      EXPECT_EQ(a["iqm"].get<double>(), iqm(m));
      EXPECT_EQ(a["optimality_gap"].get<double>(), optimality_gap(m));
    }
    // improvement.csv: P(hrssm > dreamerv3) recomputed from the raw returns' order.
    ScoreMatrix x, y;
    for (const auto& [task, values] : scores[tag]["hrssm"]) x.push_back(values);
    for (const auto& [task, values] : scores[tag]["dreamerv3"]) y.push_back(values);
    EXPECT_EQ(budget["probability_of_improvement"][0]["probability"].get<double>(), probability_of_improvement(x, y));
  }
  const auto imps = read_csv(out / "improvement.csv");
  ASSERT_EQ(imps.size(), 2u);
  EXPECT_EQ(std::stod(imps[1].at("P")), summary["probability_of_improvement"][0]["probability"].get<double>());
  // aggregates.csv: the same numbers.
  const auto aggregates = read_csv(out / "aggregates.csv");
  ASSERT_EQ(aggregates.size(), 4u);
  EXPECT_EQ(aggregates[3].at("budget"), "at2000");
  EXPECT_EQ(std::stod(aggregates[3].at("IQM")), summary["agents"][aggregates[3].at("Agent")]["iqm"].get<double>());
  EXPECT_EQ(std::stod(aggregates[3].at("IQM lower")),
            summary["agents"][aggregates[3].at("Agent")]["iqm_ci"][0].get<double>());
  // curves_<task>.csv: every eval point; each run's last is its raw score at 2000 frames.
  std::map<std::string, double> last;
  int points = 0;
  for (const char* task : {"cartpole_swingup", "walker_walk"})
    for (const auto& row : read_csv(out / ("curves_" + std::string(task) + ".csv"))) {
      last[row.at("run")] = std::stod(row.at("eval_return"));
      ++points;
    }
  EXPECT_EQ(points, 24);
  EXPECT_EQ(last, raw_by_run);
  // tables.csv: per-task means of raw returns at each budget, as summary.json's.
  int table_rows = 0;
  for (const auto& row : read_csv(out / "tables.csv")) {
    if (row.at("budget") != "at2000") continue;
    EXPECT_EQ(std::stod(row.at("hrssm mean")), summary["tasks"][row.at("Task")]["hrssm"]["mean"].get<double>());
    ++table_rows;
  }
  EXPECT_EQ(table_rows, 2);
}

TEST_F(ReportTest, PerTaskScoreRangesNormaliseEachTask) {
  HRSSM_SKIP_WITHOUT_MEDIA();
  make_run("a", "hrssm", 0, {{1000, 300}}, 0.5, "cartpole_swingup");
  make_run("b", "hrssm", 0, {{1000, 300}}, 0.5, "walker_walk");
  ReportOptions o;
  o.bootstrap.resamples = 50;
  o.normalisation.per_task["walker_walk"] = {100.0, 500.0};
  const fs::path out = root_ / "report";
  write_report(load_runs({root_ / "sweep"}), o, out);
  const json s = json::parse(read_all(out / "summary.json"));
  EXPECT_DOUBLE_EQ(s["agents"]["hrssm"]["mean"].get<double>(), (0.3 + 0.5) / 2);  // 300/1000, (300-100)/400
  EXPECT_EQ(s["normalisation"]["per_task"]["walker_walk"]["low"], 100.0);
  EXPECT_NE(read_all(out / "tables.md").find("walker_walk: (return - 100) / 400"), std::string::npos);
}

TEST_F(ReportTest, GeneralizationTableFromTheRunsEvalJsons) {
  HRSSM_SKIP_WITHOUT_MEDIA();
  const fs::path h0 = make_run("h0", "hrssm", 0, {{2000, 500}}, 0.5, "cartpole_swingup", "video");
  const fs::path h1 = make_run("h1", "hrssm", 1, {{2000, 700}}, 0.5, "cartpole_swingup", "video");
  const fs::path d0 = make_run("d0", "dreamerv3", 0, {{2000, 300}}, 0.5, "cartpole_swingup", "none");
  write_eval(h0, "video-unseen", 400, "video: 10 unseen clips");
  write_eval(h1, "video-unseen", 600, "video: 10 unseen clips");
  write_eval(h0, "none", 800, "none");
  write_eval(d0, "video-unseen", 100, "video: 10 unseen clips");
  const auto runs = load_runs({root_ / "sweep"});
  ReportOptions o;
  o.bootstrap.resamples = 50;
  const fs::path out = root_ / "report";
  const ReportResult r = write_report(runs, o, out);
  EXPECT_NE(std::find(r.files.begin(), r.files.end(), "generalization.md"), r.files.end());
  const std::string md = read_all(out / "generalization.md");
  EXPECT_NE(md.find("| task: agent (training distraction) | none | video-unseen |"), std::string::npos) << md;
  EXPECT_NE(md.find("| cartpole_swingup: dreamerv3 (none) | - | 100.0 ± 0.0 (1) |"), std::string::npos) << md;
  EXPECT_NE(md.find("| cartpole_swingup: hrssm (video) | 800.0 ± 0.0 (1) | 500.0 ± 141.4 (2) |"), std::string::npos)
      << md;
  EXPECT_NE(md.find("- `video-unseen`: video: 10 unseen clips\n"), std::string::npos) << md;
  EXPECT_NE(read_all(out / "generalization.csv").find("cartpole_swingup: hrssm (video),800,0,1,500,141.4213562373095,2"),
            std::string::npos);
  EXPECT_NE(read_all(out / "index.html").find("<h2>Generalisation</h2>"), std::string::npos);
  // A file that is not an eval result is refused, naming it.
  std::ofstream(h1 / "evals" / "broken.json") << "{\"returns\": []}";
  try {
    load_runs({root_ / "sweep"});
    FAIL() << "a broken eval JSON was accepted";
  } catch (const UsageError& e) {
    EXPECT_NE(std::string(e.what()).find("broken.json"), std::string::npos) << e.what();
  }
}

// Evals of kept checkpoints (`hrssm eval --at FRAMES`) at several budgets: a table per budget, so
// that no cell averages evals of different budgets.
TEST_F(ReportTest, GeneralizationTablesPerCheckpointBudget) {
  HRSSM_SKIP_WITHOUT_MEDIA();
  const fs::path h0 = make_run("h0", "hrssm", 0, {{2000, 500}}, 0.5, "cartpole_swingup", "video");
  const fs::path h1 = make_run("h1", "hrssm", 1, {{2000, 700}}, 0.5, "cartpole_swingup", "video");
  write_eval(h0, "none", 100, "none", 1000);
  write_eval(h1, "none", 300, "none", 1000);
  write_eval(h0, "none-final", 800, "none", 2000);
  write_eval(h1, "none-final", 900, "none", 2000);
  write_eval(h0, "video-unseen", 600, "video: 3 unseen clips", 2000);
  ReportOptions o;
  o.bootstrap.resamples = 50;
  const fs::path out = root_ / "report";
  write_report(load_runs({root_ / "sweep"}), o, out);
  const std::string md = read_all(out / "generalization.md");
  const auto at1k = md.find("## At 1000 env frames\n"), at2k = md.find("## At 2000 env frames\n");
  ASSERT_NE(at1k, std::string::npos) << md;
  ASSERT_NE(at2k, std::string::npos) << md;
  EXPECT_LT(at1k, at2k);
  const std::string first = md.substr(at1k, at2k - at1k), second = md.substr(at2k);
  EXPECT_NE(first.find("| cartpole_swingup: hrssm (video) | 200.0 ± 141.4 (2) | - | - |"), std::string::npos) << md;
  EXPECT_NE(second.find("| cartpole_swingup: hrssm (video) | - | 850.0 ± 70.7 (2) | 600.0 ± 0.0 (1) |"),
            std::string::npos)
      << md;
  const std::string csv = read_all(out / "generalization.csv");
  EXPECT_EQ(csv.rfind("frames,", 0), 0u) << csv;
  EXPECT_NE(csv.find("\n1000,cartpole_swingup: hrssm (video),200,141.4213562373095,2,,,,,,\n"), std::string::npos) << csv;
  EXPECT_NE(csv.find("\n2000,cartpole_swingup: hrssm (video),,,,850,70.71067811865476,2,600,0,1"), std::string::npos) << csv;
}

// Every src="..." and href="..." of the page.
std::vector<std::string> page_links(const std::string& html) {
  std::vector<std::string> links;
  for (const std::string attr : {"src=\"", "href=\""})
    for (auto at = html.find(attr); at != std::string::npos; at = html.find(attr, at + 1)) {
      const auto start = at + attr.size();
      links.push_back(html.substr(start, html.find('"', start) - start));
    }
  return links;
}

TEST_F(ReportTest, IndexLinksOnlyFilesThatExist) {
  HRSSM_SKIP_WITHOUT_MEDIA();
  // No train_step_seconds: no wall-clock figure, so the page must not show one.
  const fs::path h0 = make_run("h0", "hrssm", 0, {{1000, 100}, {2000, 500}}, 0.0);
  make_run("d0", "dreamerv3", 0, {{1000, 50}, {2000, 300}}, 0.0, "walker_walk");
  fs::create_directories(h0 / "eval_videos");
  std::ofstream(h0 / "eval_videos" / "eval_2000.mp4") << "not really a video";
  write_eval(h0, "none", 800, "none");
  ReportOptions o;
  o.bootstrap.resamples = 50;
  o.metrics = {"fps"};
  const fs::path out = root_ / "report";
  const ReportResult r = write_report(load_runs({root_ / "sweep"}), o, out);
  EXPECT_FALSE(fs::exists(out / "wallclock.png"));
  const std::string html = read_all(out / "index.html");
  EXPECT_EQ(html.find("wallclock.svg"), std::string::npos);
  const auto links = page_links(html);
  EXPECT_GE(links.size(), 15u);
  int images = 0;
  for (const auto& link : links) {
    EXPECT_TRUE(fs::is_regular_file(out / link)) << link;
    images += link.size() > 4 && link.substr(link.size() - 4) == ".svg";
  }
  EXPECT_NE(std::find(links.begin(), links.end(), "../sweep/runs/h0/eval_videos/eval_2000.mp4"), links.end());
  // Every figure written is on the page.
  int figures = 0;
  for (const auto& f : r.files) figures += f.size() > 4 && f.substr(f.size() - 4) == ".svg";
  EXPECT_EQ(images, figures);
  for (const auto& f : r.files) EXPECT_TRUE(fs::is_regular_file(out / f)) << f;
}

TEST_F(ReportTest, TwoReportsOfTheSameRunsAreByteIdentical) {
  HRSSM_SKIP_WITHOUT_MEDIA();
  for (int seed = 0; seed < 3; ++seed) {
    make_run("h" + std::to_string(seed), "hrssm", seed, {{1000, 100.0 * seed}, {2000, 400.0 + 10 * seed}});
    make_run("d" + std::to_string(seed), "dreamerv3", seed, {{1000, 50.0 * seed}, {2000, 200.0 + 70 * seed}});
  }
  write_eval(root_ / "sweep" / "runs" / "h0", "none", 800, "none");
  ReportOptions o;
  o.budgets = {1000.0, 2000.0};
  o.bootstrap.resamples = 500;
  const auto runs = load_runs({root_ / "sweep"});
  write_report(runs, o, root_ / "one");
  write_report(runs, o, root_ / "two");
  std::vector<std::string> one, two;
  for (const auto& e : fs::directory_iterator(root_ / "one")) one.push_back(e.path().filename().string());
  for (const auto& e : fs::directory_iterator(root_ / "two")) two.push_back(e.path().filename().string());
  std::sort(one.begin(), one.end());
  std::sort(two.begin(), two.end());
  ASSERT_EQ(one, two);
  EXPECT_GE(one.size(), 25u);
  for (const auto& f : one) EXPECT_TRUE(read_all(root_ / "one" / f) == read_all(root_ / "two" / f)) << f;
}

TEST_F(ReportTest, GradientStepsAxisTakesEachEvalRowsSteps) {
  HRSSM_SKIP_WITHOUT_MEDIA();
  const fs::path dir = root_ / "sweep" / "runs" / "h0";
  make_run("h0", "hrssm", 0, {});
  // The eval at 4000 frames comes before the 100 gradient steps logged at the same frame.
  std::ofstream(dir / kRunMetricsFile)
      << R"({"step": 2000, "eval_return": 10, "gradient_steps": 0})" "\n"
      << R"({"step": 4000, "eval_return": 20, "gradient_steps": 0})" "\n"
      << R"({"step": 4000, "gradient_steps": 100, "model_loss": 3})" "\n"
      << R"({"step": 6000, "eval_return": 40, "gradient_steps": 600, "model_loss": 2})" "\n";
  const auto runs = load_runs({root_ / "sweep"});
  EXPECT_EQ(runs[0].series.at("eval_gradient_steps").size(), 3u);
  EXPECT_EQ(runs[0].series.at("eval_gradient_steps")[1].value, 0);
  EXPECT_EQ(runs[0].series.at("gradient_steps")[1].value, 100);
  ReportOptions o;
  o.bootstrap.resamples = 50;
  o.x_axis = XAxis::gradient_steps;
  const fs::path out = root_ / "report";
  write_report(runs, o, out);
  EXPECT_EQ(json::parse(read_all(out / "summary.json"))["x_axis"], "gradient_steps");
  const auto rows = read_csv(out / "curves_cartpole_swingup.csv");
  ASSERT_EQ(rows.size(), 3u);
  EXPECT_EQ(rows[1].at("gradient_steps"), "0");
  EXPECT_EQ(rows[2].at("gradient_steps"), "600");
  EXPECT_EQ(read_csv(out / "scores.csv")[0].at("gradient_steps"), "600");
}

TEST(ReportOptionsText, BudgetsAndScoreRanges) {
  const auto budgets = parse_budgets("1e5,2.5e5,500000,last");
  ASSERT_EQ(budgets.size(), 4u);
  EXPECT_EQ(*budgets[0], 1e5);
  EXPECT_EQ(*budgets[1], 2.5e5);
  EXPECT_EQ(*budgets[2], 5e5);
  EXPECT_FALSE(budgets[3].has_value());
  EXPECT_FALSE(parse_budgets("0")[0].has_value());
  EXPECT_EQ(budget_tag(2.5e5), "at250000");
  EXPECT_EQ(budget_tag(std::nullopt), "last");
  for (const char* bad : {"", "1e5,", "abc", "-5", "1e5,100000", "nan"}) EXPECT_THROW(parse_budgets(bad), UsageError) << bad;
  const auto [task, range] = parse_score_range("cartpole_swingup=-10:900");
  EXPECT_EQ(task, "cartpole_swingup");
  EXPECT_EQ(range.low, -10.0);
  EXPECT_EQ(range.high, 900.0);
  for (const char* bad : {"cartpole_swingup", "=0:1", "t=1:1", "t=5:1", "t=a:1", "t=0:"})
    EXPECT_THROW(parse_score_range(bad), UsageError) << bad;
}

}  // namespace
}  // namespace hrssm::report
