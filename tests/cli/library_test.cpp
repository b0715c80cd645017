// hrssm as a library (include/hrssm/): `hrssm export`, load_policy and the public EnvPool on one
// tiny debug run. An exported policy acts bit for bit as the agent `hrssm eval` loads from the
// run's checkpoint; the public pool steps as the program's own pool; damaged, newer and wrong
// files are refused; and the installed package builds examples/embed, whose episode is the one
// `hrssm eval` plays (the contract test of the public API).
#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "api/acting_run.h"
#include "cli/run_setup.h"
#include "common/config.h"
#include "common/run_dir.h"
#include "hrssm/env.h"
#include "hrssm/policy.h"
#include "support/program.h"
#include "train/checkpoint.h"
#include "train/pool_views.h"

namespace hrssm {
namespace {

namespace fs = std::filesystem;

using Result = test_support::ProgramResult;
using test_support::read_all;
using test_support::run_program;

class Library : public ::testing::Test {
 protected:
  // One debug run of hrssm (EMA targets the export must leave out) on cartpole_swingup, 120
  // frames, 50-step episodes, exported to policy.hrssm; shared by the tests of this suite.
  static void SetUpTestSuite() {
    dir_ = test_support::fresh_dir("hrssm_library");
    const Result train = run_program(
        "train --preset debug --agent hrssm --task cartpole_swingup --threads 1 --quiet --steps 120 --logdir run", dir_);
    ASSERT_EQ(train.code, 0) << train.err;
    const Result exported = run_program("export --logdir run --out policy.hrssm", dir_);
    ASSERT_EQ(exported.code, 0) << exported.err;
    export_json_ = nlohmann::json::parse(exported.out);
  }
  static void TearDownTestSuite() { fs::remove_all(dir_); }
  void SetUp() override {
    if (export_json_.is_null()) GTEST_SKIP() << "the debug run or its export failed (see SetUpTestSuite)";
  }

  static std::string path(const std::string& name) { return (dir_ / name).string(); }
  static Result hrssm(const std::string& args) { return run_program(args, dir_); }

  static fs::path dir_;
  static nlohmann::json export_json_;
};

fs::path Library::dir_;
nlohmann::json Library::export_json_;

std::string copy_with(const std::string& from, const std::string& to, size_t at, char flip) {
  std::string data = read_all(from);
  data[at] = static_cast<char>(data[at] ^ flip);
  std::ofstream(to, std::ios::binary) << data;
  return to;
}

// What a thrown call said (empty when it did not throw).
template <typename F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return {};
}

// Steps the program's eval pool and the public pool side by side; the reference agent is loaded
// as `hrssm eval` loads it (whole checkpoint, optimisers included). Every act() of the two
// policies and the agent draws its posterior sample from the same seed of torch's generator.
TEST_F(Library, ExportedPolicyActsAsTheCheckpointOnThePublicPool) {
  const Config config = Config::from_yaml_file(path("run/config.yaml"));
  auto agent = agent::make_agent(config, 1, torch::kCPU);
  train::CheckpointParts parts{agent->checkpoint_modules(), agent->checkpoint_optimizers()};
  train::load_checkpoint(path("run/checkpoint.pt"), parts);
  Policy from_file = load_policy(path("policy.hrssm"));
  Policy from_dir = load_policy(path("run"));
  EXPECT_EQ(from_file.action_dim(), 1);
  EXPECT_EQ(from_file.height(), 64);
  EXPECT_EQ(from_file.run_seed(), static_cast<uint64_t>(config.get<int64_t>("seed")));

  const int n = 2;
  const auto internal = cli::make_env_pool(config, distract::distractions_from_config(config).eval, "eval", n);
  EnvPool pool(from_file.task(), from_file.env_options(), n, from_file.run_seed());
  ASSERT_EQ(pool.size(), n);
  EXPECT_EQ(pool.action_spec().dim, 1);
  EXPECT_EQ(pool.observation_spec().height, 64);
  EXPECT_EQ(pool.observation_spec().state_dim, internal->obs_dim());
  internal->reset_all();
  pool.reset();
  agent::PolicyState state;
  for (int step = 0; step < 60; ++step) {  // across the 50-step episode end (auto reset)
    ASSERT_EQ(pool.images(), internal->images()) << "step " << step;
    ASSERT_EQ(pool.is_first(), internal->is_first()) << "step " << step;
    ASSERT_EQ(pool.states(), internal->obs()) << "step " << step;
    torch::manual_seed(step);
    const torch::Tensor want = agent->policy(train::image_view(*internal), train::first_view(*internal), state, false);
    from_file.seed_torch_generator(step);
    const std::vector<float> got = from_file.act(pool.images().data(), n, pool.is_first().data());
    from_dir.seed_torch_generator(step);
    const std::vector<float> got_dir = from_dir.act(pool.images().data(), n, pool.is_first().data());
    ASSERT_EQ(std::memcmp(got.data(), want.contiguous().data_ptr<float>(), sizeof(float) * n), 0) << "step " << step;
    ASSERT_EQ(got_dir, got) << "step " << step;
    internal->step(want.contiguous().data_ptr<float>());
    pool.step(got.data());
    ASSERT_EQ(pool.rewards(), internal->rewards()) << "step " << step;
    ASSERT_EQ(pool.is_last(), internal->is_last()) << "step " << step;
  }
  // The batch size is fixed between resets.
  EXPECT_NE(error_of([&] { from_file.act(pool.images().data(), 1); }).find("call reset()"), std::string::npos);
  from_file.reset();
  EXPECT_EQ(from_file.act(pool.images().data(), 1).size(), 1u);
}

// One test (each test of this suite trains its own run under ctest): what export prints and
// writes, then the files load_policy and `hrssm export --check` refuse.
TEST_F(Library, ExportWritesACheckedFileAndDamagedNewerOrWrongFilesAreRefused) {
  EXPECT_EQ(export_json_["policy"], "policy.hrssm");
  EXPECT_EQ(export_json_["policy_format"], kPolicyFormat);
  EXPECT_EQ(export_json_["agent"], "hrssm");
  EXPECT_EQ(export_json_["task"], "cartpole_swingup");
  EXPECT_EQ(export_json_["action_dim"], 1);
  EXPECT_EQ(export_json_["frames"], 120);
  EXPECT_EQ(export_json_["bytes"], fs::file_size(path("policy.hrssm")));
  EXPECT_FALSE(export_json_.contains("config"));  // in the file, not on the terminal
  // Only the acting networks: far smaller than the checkpoint (decoder, critics, EMA targets, Adam).
  EXPECT_LT(fs::file_size(path("policy.hrssm")) * 3, fs::file_size(path("run/checkpoint.pt")));
  const Result check = hrssm("export --check policy.hrssm");
  ASSERT_EQ(check.code, 0) << check.err;
  const auto j = nlohmann::json::parse(check.out);
  EXPECT_EQ(j["gradient_steps"], export_json_["gradient_steps"]);
  EXPECT_EQ(j["hrssm_version"], version());

  const auto bytes = fs::file_size(path("policy.hrssm"));
  const std::string corrupt = copy_with(path("policy.hrssm"), path("corrupt.hrssm"), bytes / 2, 0x10);
  EXPECT_NE(error_of([&] { load_policy(corrupt); }).find("is corrupt"), std::string::npos);
  Result r = hrssm("export --check corrupt.hrssm");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("checksum does not match"), std::string::npos) << r.err;

  {
    std::ofstream truncated(path("truncated.hrssm"), std::ios::binary);
    truncated << read_all(path("policy.hrssm")).substr(0, bytes / 3);
  }
  EXPECT_NE(error_of([&] { load_policy(path("truncated.hrssm")); }).find("truncated"), std::string::npos);

  api::ActingRun run = api::load_policy_file(path("policy.hrssm"), torch::kCPU);
  api::write_policy_file(path("newer.hrssm"), run, kPolicyFormat + 1);
  const std::string newer = error_of([&] { load_policy(path("newer.hrssm")); });
  EXPECT_NE(newer.find("has format " + std::to_string(kPolicyFormat + 1)), std::string::npos) << newer;
  EXPECT_NE(newer.find("a newer hrssm wrote it"), std::string::npos) << newer;
  r = hrssm("export --check newer.hrssm");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("a newer hrssm wrote it"), std::string::npos) << r.err;

  EXPECT_NE(error_of([&] { load_policy(path("run/checkpoint.pt")); }).find("is a training checkpoint"),
            std::string::npos);
  EXPECT_NE(error_of([&] { load_policy(path("missing.hrssm")); }).find("does not exist"), std::string::npos);
  EXPECT_EQ(hrssm("export --logdir nowhere --out x.hrssm").code, 2);
  EXPECT_EQ(hrssm("export --out x.hrssm").code, 2);
}

TEST(LibraryEnv, RefusesBadOptionsWithTheirNames) {
  EnvOptions o;
  EXPECT_NE(error_of([&] { EnvPool("no_such_task", o, 1, 0); }).find("no_such_task"), std::string::npos);
  o.distraction = "sparkles";
  EXPECT_NE(error_of([&] { EnvPool("cartpole_swingup", o, 1, 0); }).find("sparkles"), std::string::npos);
  o = {};
  o.action_repeat = -1;  // 0 is the task's own
  EXPECT_NE(error_of([&] { EnvPool("cartpole_swingup", o, 1, 0); }).find("action_repeat"), std::string::npos);
  EXPECT_EQ(task_action_spec("walker_walk").dim, 6);
  const auto names = task_names();
  EXPECT_NE(std::find(names.begin(), names.end(), "cartpole_swingup"), names.end());
}

// The installed package: config files free of this tree's paths, and examples/embed built
// against it alone, playing the episode `hrssm eval --episodes 1 --envs 1` plays.
TEST_F(Library, InstalledPackageBuildsTheEmbedExample) {
  const std::string prefix = path("prefix");
  const std::string quiet = " > " + path("cmake.log") + " 2>&1";
  ASSERT_EQ(std::system(("cmake --install '" HRSSM_BUILD_DIR "' --prefix '" + prefix + "'" + quiet).c_str()), 0)
      << read_all(path("cmake.log"));
  for (const auto& e : fs::directory_iterator(fs::path(prefix) / "lib" / "cmake" / "hrssm")) {
    const std::string text = read_all(e.path());
    EXPECT_EQ(text.find(HRSSM_BUILD_DIR), std::string::npos) << e.path();
    EXPECT_EQ(text.find(HRSSM_SOURCE_DIR "/"), std::string::npos) << e.path();
  }
  ASSERT_TRUE(fs::exists(fs::path(prefix) / "include" / "hrssm" / "policy.h"));
  ASSERT_TRUE(fs::exists(fs::path(prefix) / "bin" / "hrssm"));
  const std::string build = path("embed-build");
  const std::string configure = "cmake -S '" HRSSM_SOURCE_DIR "/examples/embed' -B '" + build +
                                "' -DCMAKE_BUILD_TYPE=Release -DCMAKE_PREFIX_PATH='" + prefix + "'";
  ASSERT_EQ(std::system((configure + quiet).c_str()), 0) << read_all(path("cmake.log"));
  ASSERT_EQ(std::system(("cmake --build '" + build + "'" + quiet).c_str()), 0) << read_all(path("cmake.log"));

  const std::string run = "'" + build + "/embed_example' policy.hrssm cartpole_swingup";
  ASSERT_EQ(std::system(("cd '" + dir_.string() + "' && " + run + " > embed.txt 2>&1").c_str()), 0)
      << read_all(path("embed.txt"));
  const std::string out = read_all(path("embed.txt"));
  const std::string last = out.substr(out.rfind('{'));
  const auto j = nlohmann::json::parse(last);
  EXPECT_EQ(j["steps"], 50);
  const Result eval = hrssm("eval --logdir run --episodes 1 --envs 1 --threads 1");
  ASSERT_EQ(eval.code, 0) << eval.err;
  EXPECT_DOUBLE_EQ(j["return"].get<double>(), nlohmann::json::parse(eval.out)["returns"][0].get<double>());
}

}  // namespace
}  // namespace hrssm
