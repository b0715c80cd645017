// Faults a run meets: a damaged run directory is refused by name with exit code 2 by every
// command that reads it, and nothing is written; a damaged replay can be dropped with explicit
// consent; a diverging run stops with a message and exit code 3 instead of a crash.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "cli/program.h"

namespace hrssm {
namespace {

namespace fs = std::filesystem;
using testing::read_file;

class CorruptFilesTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("hrssm_corrupt_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    logdir_ = dir_ / "run";
  }
  void TearDown() override { fs::remove_all(dir_); }
  testing::ProgramResult hrssm(const std::string& args) const { return testing::run_program(args, dir_); }
  std::string train(const std::string& steps) const {
    return "train --preset debug --task cartpole_balance --threads 1 --quiet --steps " + steps + " --logdir " +
           logdir_.string();
  }
  static void flip_byte(const fs::path& file, size_t at) {
    std::string bytes = read_file(file);
    bytes[at] = static_cast<char>(bytes[at] ^ 0x40);
    std::ofstream(file, std::ios::binary | std::ios::trunc) << bytes;
  }
  // The replay slot the checkpoint points to.
  fs::path replay_dir() const {
    for (const char* slot : {"replay_0", "replay_1"})
      if (fs::exists(logdir_ / slot / "index.json")) return logdir_ / slot;
    return {};
  }
  fs::path dir_, logdir_;
};

TEST_F(CorruptFilesTest, ACorruptCheckpointIsRefusedByTrainEvalAndProbe) {
  ASSERT_EQ(hrssm(train("120")).code, 0);
  const fs::path checkpoint = logdir_ / "checkpoint.pt";
  const std::string good = read_file(checkpoint);
  const std::string config = read_file(logdir_ / "config.yaml");
  flip_byte(checkpoint, good.size() / 2);
  for (const std::string& args : {train("160"), "eval --logdir " + logdir_.string() + " --episodes 1 --threads 1",
                                  "probe --logdir " + logdir_.string() + " --threads 1"}) {
    const testing::ProgramResult r = hrssm(args);
    EXPECT_EQ(r.code, 2) << args << "\n" << r.err;
    EXPECT_NE(r.err.find("checkpoint '" + checkpoint.string() + "' is corrupt"), std::string::npos) << r.err;
  }
  EXPECT_EQ(read_file(logdir_ / "config.yaml"), config);  // nothing rewritten

  std::ofstream(checkpoint, std::ios::binary | std::ios::trunc) << good.substr(0, good.size() / 3);
  const testing::ProgramResult r = hrssm("eval --logdir " + logdir_.string() + " --episodes 1 --threads 1");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("is truncated or damaged"), std::string::npos) << r.err;
}

TEST_F(CorruptFilesTest, ACorruptReplayNeedsConsentToBeDropped) {
  ASSERT_EQ(hrssm(train("120")).code, 0);
  const fs::path chunk = replay_dir() / "chunk_0.bin";
  ASSERT_TRUE(fs::exists(chunk));
  flip_byte(chunk, 100);
  testing::ProgramResult r = hrssm(train("160"));
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("'" + chunk.string() + "' is corrupt"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("--allow-replay-reset"), std::string::npos) << r.err;

  r = hrssm(train("160") + " --allow-replay-reset");
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("resuming from the checkpoint with an empty replay"), std::string::npos) << r.err;
  // The run went on from its checkpoint (120 frames) past the new length (the prefill of 50
  // policy steps, 100 frames, runs again first), with a fresh replay that loads.
  const std::string metrics = read_file(logdir_ / "metrics.jsonl");
  const size_t last = metrics.rfind("{\"step\":");
  ASSERT_NE(last, std::string::npos);
  EXPECT_EQ(std::stoi(metrics.substr(last + 8)), 220) << metrics.substr(last, 40);
  r = hrssm(train("240"));
  EXPECT_EQ(r.code, 0) << r.err;
}

TEST_F(CorruptFilesTest, ADivergingRunStopsWithAMessageAndExitCodeThree) {
  const testing::ProgramResult r =
      hrssm(train("400") + " --set model.lr=1e30 --set actor.lr=1e30 --set critic.lr=1e30");
  EXPECT_EQ(r.code, 3) << r.err;
  EXPECT_NE(r.err.find("hrssm train: training diverged at "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("Lower the learning rates"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("internal error"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("frame #"), std::string::npos) << "no LibTorch stack dump\n" << r.err;
}

}  // namespace
}  // namespace hrssm
