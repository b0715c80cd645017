// `hrssm train --nproc 2` end to end (Gloo on 127.0.0.1, debug preset): the launcher, the ranks'
// files, resume with the same world size, refusal of another one, a killed rank, and rendezvous
// errors of a rank started by hand; `hrssm debug dump-step --nproc 2` against one process.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "dist/port.h"
#include "io/npy.h"
#include "support/program.h"

namespace fs = std::filesystem;

namespace {

using Result = ::hrssm::test_support::ProgramResult;
using ::hrssm::test_support::read_all;

class DataParallel : public ::hrssm::test_support::ProgramTest {
 protected:
  // A small run: 16x16 frames, one torch thread per rank.
  static std::string train_args(const std::string& agent, const std::string& more) {
    return "train --preset debug --agent " + agent + " --task cartpole_balance --threads 1 --quiet --logdir run "
           "--set 'env.size=[16, 16]' --set hrssm.patch_size=4 --set run.tensorboard=false " + more;
  }
};

int64_t count_lines(const fs::path& p) {
  std::ifstream in(p);
  std::string line;
  int64_t n = 0;
  while (std::getline(in, line)) n += !line.empty();
  return n;
}

TEST_F(DataParallel, TwoRanksTrainCheckpointAndResume) {
  Result r = hrssm(train_args("hrssm", "--nproc 2 --steps 200"));
  ASSERT_EQ(r.code, 0) << r.err;
  const fs::path run = dir_ / "run";
  ASSERT_TRUE(fs::exists(run / "checkpoint.pt"));
  // Each rank its shard and state; the single-process layout is not used.
  for (int k = 0; k < 2; ++k) {
    const fs::path rank = run / "replay" / ("rank-" + std::to_string(k));
    EXPECT_TRUE(fs::exists(rank / "store" / "index_0.json") || fs::exists(rank / "store" / "index_1.json")) << rank;
  }
  EXPECT_FALSE(fs::exists(run / "replay_store"));
  EXPECT_NE(read_all(run / "config.yaml").find("world_size: 2"), std::string::npos);
  // Rank 0 alone writes the metrics: one row per log, frames of both ranks together.
  nlohmann::json last;
  {
    std::ifstream in(run / "metrics.jsonl");
    std::string line;
    while (std::getline(in, line))
      if (!line.empty()) last = nlohmann::json::parse(line);
  }
  EXPECT_EQ(last["step"].get<int64_t>(), 200);
  const int64_t rows = count_lines(run / "metrics.jsonl");

  // debug run-state reads one rank at a time: the frames of both ranks, each rank's own shard.
  for (int k = 0; k < 2; ++k) {
    const Result state = hrssm("debug run-state --logdir run --rank " + std::to_string(k));
    ASSERT_EQ(state.code, 0) << state.err;
    const nlohmann::json j = nlohmann::json::parse(state.out.substr(state.out.find('{')));
    EXPECT_EQ(j["world_size"].get<int>(), 2);
    EXPECT_EQ(j["rank"].get<int>(), k);
    EXPECT_EQ(j["frames"].get<int64_t>(), 200);
    EXPECT_EQ(j["policy_steps"].get<int64_t>(), 50);  // this rank: 200 frames / (action repeat 2 x 2 ranks)
    EXPECT_GT(j["replay_steps"].get<int64_t>(), 0);
  }
  const Result no_rank = hrssm("debug run-state --logdir run --rank 2");
  EXPECT_EQ(no_rank.code, 2) << no_rank.err;
  EXPECT_NE(no_rank.err.find("has 2 rank(s), 0..1"), std::string::npos) << no_rank.err;

  // Resume with the same world size (taken from the run's config.yaml: no --nproc needed).
  r = hrssm("train --logdir run --steps 320");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("resuming at 200 frames"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("2 ranks (gloo)"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("done at 320 frames"), std::string::npos) << r.err;
  EXPECT_GT(count_lines(run / "metrics.jsonl"), rows);

  // Another world size is refused with exit 2, naming both.
  r = hrssm("train --logdir run --steps 400 --nproc 3 --set batch_size=3");
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("dist.world_size: 2"), std::string::npos) << r.err;
  r = hrssm("train --logdir run --steps 400 --nproc 1 --override-config");
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("was trained with 2 rank(s), not 1"), std::string::npos) << r.err;
}

TEST_F(DataParallel, BatchMustDivideByTheWorldSize) {
  const Result r = hrssm(train_args("dreamerv3", "--nproc 3 --steps 100"));
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("batch_size 2 is the global batch and must divide by dist.world_size 3"), std::string::npos)
      << r.err;
  EXPECT_FALSE(fs::exists(dir_ / "run"));
}

// The pid of the child of `parent` whose environment has RANK=<rank>, or -1.
pid_t find_rank(pid_t parent, int rank) {
  for (const auto& e : fs::directory_iterator("/proc")) {
    const std::string name = e.path().filename();
    if (name.find_first_not_of("0123456789") != std::string::npos) continue;
    std::ifstream stat(e.path() / "stat");
    std::string pid, comm, state;
    long ppid = 0;
    if (!(stat >> pid >> comm >> state >> ppid) || ppid != parent) continue;
    std::ifstream env(e.path() / "environ", std::ios::binary);
    std::string var;
    while (std::getline(env, var, '\0'))
      if (var == "RANK=" + std::to_string(rank)) return static_cast<pid_t>(std::stol(name));
  }
  return -1;
}

TEST_F(DataParallel, AKilledRankStopsTheOthersAndTheLauncherNamesIt) {
  const std::string args = train_args("dreamerv3", "--nproc 2 --steps 100000");
  const pid_t launcher = ::fork();
  ASSERT_GE(launcher, 0);
  if (launcher == 0) {
    ::chdir(dir_.c_str());
    const std::string cmd = "exec '" HRSSM_BIN "' " + args + " > stdout.txt 2> stderr.txt";
    ::execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  // Wait until the ranks train (rank 0 wrote config.yaml after the rendezvous), then kill rank 1.
  const auto start = std::chrono::steady_clock::now();
  pid_t victim = -1;
  while (std::chrono::steady_clock::now() - start < std::chrono::seconds(120)) {
    if (fs::exists(dir_ / "run" / "config.yaml") && (victim = find_rank(launcher, 1)) > 0) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  ASSERT_GT(victim, 0) << read_all(dir_ / "stderr.txt");
  std::this_thread::sleep_for(std::chrono::seconds(2));
  ASSERT_EQ(::kill(victim, SIGKILL), 0);
  const auto killed = std::chrono::steady_clock::now();
  int status = 0;
  pid_t done = 0;
  while ((done = ::waitpid(launcher, &status, WNOHANG)) == 0 &&
         std::chrono::steady_clock::now() - killed < std::chrono::seconds(60))
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  if (done == 0) {
    ::kill(launcher, SIGKILL);
    ::waitpid(launcher, &status, 0);
    FAIL() << "the launcher did not stop within 60 s of a rank's death";
  }
  const double took = std::chrono::duration<double>(std::chrono::steady_clock::now() - killed).count();
  EXPECT_LT(took, 30.0);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 128 + SIGKILL);
  const std::string err = read_all(dir_ / "stderr.txt");
  EXPECT_NE(err.find("rank 1 of 2 was killed by signal 9"), std::string::npos) << err;
  EXPECT_EQ(find_rank(launcher, 0), -1);  // rank 0 is gone too
}

TEST_F(DataParallel, RendezvousErrorsOfARankStartedByHand) {
  const int port = hrssm::dist::free_loopback_port();  // no rank 0 there
  const auto start = std::chrono::steady_clock::now();
  Result r = hrssm(train_args("dreamerv3", "--steps 100 --rank 1 --world-size 2 --master 127.0.0.1:" +
                                               std::to_string(port) + " --set dist.connect_timeout=2"));
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("rank 1 cannot reach the rendezvous store of rank 0 at 127.0.0.1:" + std::to_string(port)),
            std::string::npos)
      << r.err;
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 60.0);
  // WORLD_SIZE and --nproc that disagree.
  r = hrssm(train_args("dreamerv3", "--steps 100 --nproc 2"), "RANK=0 WORLD_SIZE=3");
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("contradicts --nproc / dist.world_size 2"), std::string::npos) << r.err;
}

// The float32 values of a dumped array.
std::vector<float> npy_floats(const fs::path& path) {
  const hrssm::io::NpyArray a = hrssm::io::read_npy(path.string());
  EXPECT_EQ(a.descr, "<f4") << path;
  std::vector<float> v(a.bytes.size() / sizeof(float));
  std::memcpy(v.data(), a.bytes.data(), v.size() * sizeof(float));
  return v;
}

// Issue 17: ranks that train on identical data reproduce the single process. One gradient step
// of the whole agent (world model, actor, critic, EMA targets, slow critic, return normaliser)
// with the same seed and batch on 2 ranks against 1: the step's gradients are averaged over the
// ranks (equal ones, whose mean is exactly the single process's gradient), and rank 1 starts
// from zeroed parameters that only rank 0's broadcast corrects. Everything is bit-identical but
// the return normaliser's quantiles, taken over both ranks' returns: the 5th/95th percentile of
// the returns twice interpolates between other neighbours than of the returns once.
TEST_F(DataParallel, TwoRanksWithTheSameBatchReproduceOneProcess) {
  const std::string args = "debug dump-step --preset debug --agent hrssm --synthetic --seed 3 --threads 1 "
                           "--set 'env.size=[16, 16]' --set hrssm.patch_size=4 ";
  const Result one = hrssm(args + "--out one");
  ASSERT_EQ(one.code, 0) << one.err;
  const Result two = hrssm(args + "--nproc 2 --out two");
  ASSERT_EQ(two.code, 0) << two.err;
  const nlohmann::json a = nlohmann::json::parse(read_all(dir_ / "one" / "index.json"));
  const nlohmann::json b = nlohmann::json::parse(read_all(dir_ / "two" / "index.json"));
  EXPECT_EQ(a["world_size"], 1);
  EXPECT_EQ(b["world_size"], 2);
  EXPECT_EQ(b["ranks_identical"], true);
  ASSERT_EQ(a["arrays"].size(), b["arrays"].size());
  int compared = 0, changed = 0;
  for (const auto& [name, entry] : a["arrays"].items()) {
    const bool params = name.rfind("params_", 0) == 0, loss = name.rfind("loss/", 0) == 0;
    if ((!params && !loss) || entry["dtype"] != "<f4") continue;
    ASSERT_TRUE(b["arrays"].contains(name)) << name;
    const std::vector<float> x = npy_floats(dir_ / "one" / entry["file"].get<std::string>());
    const std::vector<float> y = npy_floats(dir_ / "two" / b["arrays"][name]["file"].get<std::string>());
    ASSERT_EQ(x.size(), y.size()) << name;
    const bool quantiles = name.find("return_normalizer") != std::string::npos || name.rfind("loss/ema_", 0) == 0;
    if (quantiles) {
      for (size_t i = 0; i < x.size(); ++i)
        ASSERT_NEAR(x[i], y[i], 1e-6 + 1e-5 * std::abs(x[i])) << name << "[" << i << "]";
    } else {
      ASSERT_EQ(x, y) << name;
    }
    ++compared;
    if (name.rfind("params_after/", 0) == 0) {
      const std::string before = "params_before/" + name.substr(13);
      changed += npy_floats(dir_ / "one" / a["arrays"][before]["file"].get<std::string>()) != x;
    }
  }
  EXPECT_GT(compared, 100);
  ASSERT_GT(a["losses"].size(), 5u);
  EXPECT_EQ(nlohmann::json::parse(two.out)["losses"], b["losses"]);  // the printed summary
  EXPECT_GT(changed, 50);  // the step trained: most parameters moved
  for (const auto& [key, value] : a["losses"].items())
    EXPECT_NEAR(value.get<double>(), b["losses"][key].get<double>(), 1e-5 * std::max(1.0, std::abs(value.get<double>())))
        << key;
}

// A diverging data-parallel run (rates of 1e30) stops on every rank together with the state
// from before the breaking step saved: a rank that sees NaN probabilities does not throw inside
// a step the other waits in (nn::defer_cpu_sampling_checks), and the ranks agree at the next
// stop check. `eval` loads the saved state and two ranks with sane rates resume from it.
TEST_F(DataParallel, ADivergingRunSavesTheLastGoodStateOnEveryRank) {
  const std::string rates = " --set model.lr=1e30 --set actor.lr=1e30 --set critic.lr=1e30";
  Result r = hrssm(train_args("hrssm", "--nproc 2 --steps 400" + rates));
  ASSERT_EQ(r.code, 3) << r.err;
  EXPECT_NE(r.err.find("hrssm train: training diverged at "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("the probabilities of a categorical draw are NaN or Inf"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("The state from before gradient step 1 is saved in "),
            std::string::npos)
      << r.err;
  EXPECT_EQ(r.err.find("the other ranks were stopped"), std::string::npos) << "both ranks end together\n" << r.err;
  EXPECT_EQ(r.err.find("No checkpoint was written"), std::string::npos) << r.err;
  const fs::path run = dir_ / "run";
  ASSERT_TRUE(fs::exists(run / "checkpoint.pt"));

  r = hrssm("eval --logdir run --episodes 1 --threads 1 --device cpu");
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json eval = nlohmann::json::parse(r.out);
  EXPECT_EQ(eval["gradient_steps"], 0);  // the weights from before the first update
  ASSERT_EQ(eval["returns"].size(), 1u);
  EXPECT_TRUE(std::isfinite(eval["returns"][0].get<double>()));

  r = hrssm("train --logdir run --steps 400 --threads 1 --set model.lr=1e-4 --set actor.lr=3e-5 --set critic.lr=3e-5 "
            "--override-config");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find(" frames, 0 gradient steps"), std::string::npos) << r.err;  // "resuming at F frames, 0 ..."
  EXPECT_NE(r.err.find("2 ranks (gloo)"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("hrssm train: done at 400 frames"), std::string::npos) << r.err;
}

}  // namespace
