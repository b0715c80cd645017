#include "sweep/spec.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "common/error.h"

namespace hrssm::sweep {
namespace {

namespace fs = std::filesystem;

bool has_pair(const std::vector<std::string>& args, const std::string& flag, const std::string& value) {
  for (size_t i = 0; i + 1 < args.size(); ++i)
    if (args[i] == flag && args[i + 1] == value) return true;
  return false;
}

SweepSpec two_by_two() {
  SweepSpec s;
  s.agents = {"hrssm", "dreamerv3"};
  s.tasks = {"cartpole_swingup"};
  s.seeds = {0, 1};
  s.distractions = {"none", "video"};
  s.distraction_source = "/media/clips";
  s.presets = {"small"};
  s.steps = "20000";
  s.sets = {"run.eval_every=2000"};
  return s;
}

TEST(SweepPlan, GridIsTheProductInSeedTaskDistractionAgentOrder) {
  const auto runs = plan_runs(two_by_two());
  ASSERT_EQ(runs.size(), 8u);
  EXPECT_EQ(runs[0].name, "cartpole_swingup-none-hrssm-s0");
  EXPECT_EQ(runs[1].name, "cartpole_swingup-none-dreamerv3-s0");
  EXPECT_EQ(runs[2].name, "cartpole_swingup-video-hrssm-s0");
  EXPECT_EQ(runs[4].name, "cartpole_swingup-none-hrssm-s1");
  EXPECT_EQ(runs[7].name, "cartpole_swingup-video-dreamerv3-s1");
  EXPECT_EQ(runs[7].label(), "dreamerv3");
}

TEST(SweepPlan, TrainArgumentsCarryEverySetting) {
  const auto runs = plan_runs(two_by_two());
  const auto& none = runs[0].train_args;  // hrssm, none, seed 0
  EXPECT_EQ(none.front(), "train");
  EXPECT_TRUE(has_pair(none, "--agent", "hrssm"));
  EXPECT_TRUE(has_pair(none, "--task", "cartpole_swingup"));
  EXPECT_TRUE(has_pair(none, "--seed", "0"));
  EXPECT_TRUE(has_pair(none, "--distraction", "none"));
  EXPECT_TRUE(has_pair(none, "--preset", "small"));
  EXPECT_TRUE(has_pair(none, "--steps", "20000"));
  EXPECT_TRUE(has_pair(none, "--set", "run.eval_every=2000"));
  // The source goes only to the modes that read frames.
  EXPECT_EQ(std::find(none.begin(), none.end(), "--distraction-source"), none.end());
  EXPECT_TRUE(has_pair(runs[2].train_args, "--distraction-source", "/media/clips"));
}

TEST(SweepPlan, VaryAxesMultiplyTheGridAndNameTheRuns) {
  SweepSpec s;
  s.agents = {"hrssm"};
  s.tasks = {"walker_walk"};
  s.seeds = {3};
  s.vary = {parse_vary("rssm.deter=256,512"), parse_vary("model.lr=1e-4, 3e-4")};
  const auto runs = plan_runs(s);
  ASSERT_EQ(runs.size(), 4u);
  EXPECT_EQ(runs[0].name, "walker_walk-none-hrssm-s3-rssm.deter=256-model.lr=1e-4");
  EXPECT_EQ(runs[3].name, "walker_walk-none-hrssm-s3-rssm.deter=512-model.lr=3e-4");
  EXPECT_EQ(runs[1].label(), "hrssm rssm.deter=256 model.lr=3e-4");
  EXPECT_TRUE(has_pair(runs[1].train_args, "--set", "model.lr=3e-4"));
  EXPECT_TRUE(has_pair(runs[1].train_args, "--set", "rssm.deter=256"));
}

TEST(SweepPlan, BadGridsAreUsageErrors) {
  SweepSpec s = two_by_two();
  s.agents = {};
  EXPECT_THROW(plan_runs(s), UsageError);
  s = two_by_two();
  s.seeds = {1, 1};
  EXPECT_THROW(plan_runs(s), UsageError);
  s = two_by_two();
  s.sets = {"run.steps"};
  EXPECT_THROW(plan_runs(s), UsageError);
  EXPECT_THROW(parse_vary("rssm.deter"), UsageError);
  EXPECT_THROW(parse_vary("rssm.deter="), UsageError);
}

TEST(SweepPlan, SplitListTrimsAndDropsEmptyItems) {
  EXPECT_EQ(split_list(" a, b,,c "), (std::vector<std::string>{"a", "b", "c"}));
  EXPECT_TRUE(split_list("").empty());
}

TEST(SweepFile, ReadsListsMappingsAndCommaStrings) {
  const fs::path path = fs::temp_directory_path() / "hrssm_sweep_spec_test.yaml";
  std::ofstream(path) << "agents: [hrssm, dreamerv3]\n"
                         "tasks: cartpole_swingup, walker_walk\n"
                         "seeds: [0, 1, 2]\n"
                         "distractions: [none]\n"
                         "preset: small\n"
                         "steps: 5e4\n"
                         "set: {run.eval_every: 2000}\n"
                         "vary: {rssm.deter: [256, 512]}\n"
                         "jobs: 2\n";
  const SweepSpec s = spec_from_yaml_file(path.string());
  EXPECT_EQ(s.agents, (std::vector<std::string>{"hrssm", "dreamerv3"}));
  EXPECT_EQ(s.tasks, (std::vector<std::string>{"cartpole_swingup", "walker_walk"}));
  EXPECT_EQ(s.seeds, (std::vector<int64_t>{0, 1, 2}));
  EXPECT_EQ(s.presets, (std::vector<std::string>{"small"}));
  EXPECT_EQ(s.steps, "5e4");
  EXPECT_EQ(s.sets, (std::vector<std::string>{"run.eval_every=2000"}));
  ASSERT_EQ(s.vary.size(), 1u);
  EXPECT_EQ(s.vary[0].values, (std::vector<std::string>{"256", "512"}));
  EXPECT_EQ(s.jobs, 2);
  EXPECT_EQ(plan_runs(s).size(), 2u * 2u * 3u * 2u);

  std::ofstream(path) << "agent: hrssm\n";
  EXPECT_THROW(spec_from_yaml_file(path.string()), UsageError);
  std::ofstream(path) << "seeds: [zero]\n";
  EXPECT_THROW(spec_from_yaml_file(path.string()), UsageError);
  fs::remove(path);
}


TEST(SweepFile, ExpandsEnvironmentVariablesAndReadsEvaluations) {
  const fs::path path = fs::temp_directory_path() / ("hrssm_sweep_env_" + std::to_string(::getpid()) + ".yaml");
  ::setenv("HRSSM_TEST_TRAIN", "/clips/train", 1);
  ::setenv("HRSSM_TEST_EVAL", "/clips/eval", 1);
  std::ofstream(path) << "agents: [hrssm]\ntasks: [cartpole_swingup]\ndistractions: [none, video]\n"
                         "distraction_source: ${HRSSM_TEST_TRAIN}\n"
                         "eval_source: ${HRSSM_TEST_EVAL}\n"
                         "set: {distraction.frames: 1000, run.note: \"a${HRSSM_TEST_EVAL}b\"}\n"
                         "evals:\n"
                         "  - {name: unseen, distraction: video, source: \"${HRSSM_TEST_EVAL}\", episodes: 7, at: 1e5}\n"
                         "  - {name: clean, distraction: none}\n";
  const SweepSpec s = spec_from_yaml_file(path.string());
  EXPECT_EQ(s.distraction_source, "/clips/train");
  EXPECT_EQ(s.eval_source, "/clips/eval");
  EXPECT_EQ(s.sets, (std::vector<std::string>{"distraction.frames=1000", "run.note=a/clips/evalb"}));
  ASSERT_EQ(s.evals.size(), 2u);
  EXPECT_EQ(s.evals[0].name, "unseen");
  EXPECT_EQ(s.evals[0].source, "/clips/eval");
  EXPECT_EQ(s.evals[0].episodes, 7);
  EXPECT_EQ(s.evals[1].episodes, 10);  // the default
  EXPECT_EQ(eval_args(s.evals[0]), (std::vector<std::string>{"eval", "--episodes", "7", "--distraction", "video",
                                                              "--distraction-source", "/clips/eval", "--at", "1e5"}));
  EXPECT_EQ(eval_args(s.evals[1]), (std::vector<std::string>{"eval", "--episodes", "10", "--distraction", "none"}));

  // The evaluation source goes, like the training one, only to runs whose mode reads frames.
  const auto runs = plan_runs(s);
  ASSERT_EQ(runs.size(), 2u);
  EXPECT_EQ(std::find(runs[0].train_args.begin(), runs[0].train_args.end(), "--eval-distraction-source"),
            runs[0].train_args.end());
  EXPECT_TRUE(has_pair(runs[1].train_args, "--eval-distraction-source", "/clips/eval"));
  EXPECT_TRUE(has_pair(runs[1].train_args, "--distraction-source", "/clips/train"));

  // An unset variable is named; so are bad evaluations.
  ::unsetenv("HRSSM_TEST_EVAL");
  try {
    spec_from_yaml_file(path.string());
    ADD_FAILURE() << "accepted an unset variable";
  } catch (const UsageError& e) {
    EXPECT_NE(std::string(e.what()).find("${HRSSM_TEST_EVAL}, which is not set"), std::string::npos) << e.what();
  }
  for (const std::string bad : {"evals: [{name: a}]\n", "evals: [{distraction: none}]\n",
                                "evals: [{name: a, distraction: none}, {name: a, distraction: video}]\n",
                                "evals: [{name: a, distraction: none, episodes: 0}]\n",
                                "evals: [{name: a/b, distraction: none}]\n",
                                "evals: [{name: a, distraction: none, bogus: 1}]\n", "evals: {name: a}\n",
                                "evals: [{name: a, distraction: none, at: 1.5}]\n",
                                "evals: [{name: a, distraction: none, at: 1e5x}]\n",
                                "distraction_source: ${HRSSM_TEST_UNCLOSED\n"}) {
    std::ofstream(path, std::ios::trunc) << bad;
    EXPECT_THROW(spec_from_yaml_file(path.string()), UsageError) << bad;
  }
  ::unsetenv("HRSSM_TEST_TRAIN");
  fs::remove(path);
}

TEST(ExpandEnv, ReplacesEveryVariableAndKeepsTheRest) {
  ::setenv("HRSSM_TEST_A", "x", 1);
  ::setenv("HRSSM_TEST_B", "yz", 1);
  EXPECT_EQ(expand_env("${HRSSM_TEST_A}/${HRSSM_TEST_B}-${HRSSM_TEST_A}", "t"), "x/yz-x");
  EXPECT_EQ(expand_env("no variables $HOME {}", "t"), "no variables $HOME {}");
  ::setenv("HRSSM_TEST_B", "", 1);
  EXPECT_THROW(expand_env("${HRSSM_TEST_B}", "t"), UsageError);  // empty counts as unset
  ::unsetenv("HRSSM_TEST_A");
  ::unsetenv("HRSSM_TEST_B");
}

}  // namespace
}  // namespace hrssm::sweep
