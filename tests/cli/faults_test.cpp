// Faults a run meets: a damaged run directory is refused by name with exit code 2 by every
// command that reads it, and nothing is written; a damaged replay can be dropped with explicit
// consent; a diverging run stops with a message and exit code 3 instead of a crash; a full disk
// stops a run with exit code 74 and keeps its last checkpoint; SIGKILL never leaves a torn
// video or image under its final name. (scripts/chaos.sh kills training runs.)
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>

#include "common/atomic_file.h"
#include "io/image.h"
#include "io/video_reader.h"
#include "support/media.h"
#include "support/program.h"

namespace hrssm {
namespace {

namespace fs = std::filesystem;
using test_support::ProgramResult;
using test_support::read_all;

class CorruptFilesTest : public test_support::ProgramTest {
 protected:
  std::string train(const std::string& steps) const {
    return "train --preset debug --task cartpole_balance --threads 1 --quiet --steps " + steps + " --logdir " +
           logdir_.string();
  }
  static void flip_byte(const fs::path& file, size_t at) {
    std::string bytes = read_all(file);
    bytes[at] = static_cast<char>(bytes[at] ^ 0x40);
    std::ofstream(file, std::ios::binary | std::ios::trunc) << bytes;
  }
  // The replay's folder (chunk files and the checkpoint's index).
  fs::path replay_dir() const { return logdir_ / "replay_store"; }
  // The names of the files in the replay's folder.
  std::set<std::string> replay_files() const {
    std::set<std::string> names;
    for (const auto& e : fs::directory_iterator(replay_dir())) names.insert(e.path().filename().string());
    return names;
  }
  const fs::path logdir_ = dir_ / "run";
};

TEST_F(CorruptFilesTest, ACorruptCheckpointIsRefusedByTrainEvalAndProbe) {
  ASSERT_EQ(hrssm(train("120")).code, 0);
  const fs::path checkpoint = logdir_ / "checkpoint.pt";
  const std::string good = read_all(checkpoint);
  const std::string config = read_all(logdir_ / "config.yaml");
  flip_byte(checkpoint, good.size() / 2);
  for (const std::string& args : {train("160"), "eval --logdir " + logdir_.string() + " --episodes 1 --threads 1",
                                  "probe --logdir " + logdir_.string() + " --threads 1"}) {
    const ProgramResult r = hrssm(args);
    EXPECT_EQ(r.code, 2) << args << "\n" << r.err;
    EXPECT_NE(r.err.find("checkpoint '" + checkpoint.string() + "' is corrupt"), std::string::npos) << r.err;
  }
  EXPECT_EQ(read_all(logdir_ / "config.yaml"), config);  // nothing rewritten

  std::ofstream(checkpoint, std::ios::binary | std::ios::trunc) << good.substr(0, good.size() / 3);
  const ProgramResult r = hrssm("eval --logdir " + logdir_.string() + " --episodes 1 --threads 1");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("is truncated or damaged"), std::string::npos) << r.err;
}

TEST_F(CorruptFilesTest, ACorruptReplayNeedsConsentToBeDropped) {
  ASSERT_EQ(hrssm(train("120")).code, 0);
  const fs::path chunk = replay_dir() / "chunk_0.bin";
  ASSERT_TRUE(fs::exists(chunk));
  flip_byte(chunk, 100);
  ProgramResult r = hrssm(train("160"));
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("'" + chunk.string() + "' is corrupt"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("--allow-replay-reset"), std::string::npos) << r.err;

  r = hrssm(train("160") + " --allow-replay-reset");
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("resuming from the checkpoint with an empty replay"), std::string::npos) << r.err;
  // The run went on from its checkpoint (120 frames) past the new length (the prefill of 50
  // policy steps, 100 frames, runs again first), with a fresh replay that loads.
  const std::string metrics = read_all(logdir_ / "metrics.jsonl");
  const size_t last = metrics.rfind("{\"step\":");
  ASSERT_NE(last, std::string::npos);
  EXPECT_EQ(std::stoi(metrics.substr(last + 8)), 220) << metrics.substr(last, 40);
  r = hrssm(train("240"));
  EXPECT_EQ(r.code, 0) << r.err;
}

TEST_F(CorruptFilesTest, ADivergingRunStopsWithAMessageAndExitCodeThree) {
  const ProgramResult r =
      hrssm(train("400") + " --set model.lr=1e30 --set actor.lr=1e30 --set critic.lr=1e30");
  EXPECT_EQ(r.code, 3) << r.err;
  EXPECT_NE(r.err.find("hrssm train: training diverged at "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("Lower the learning rates"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("internal error"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("frame #"), std::string::npos) << "no LibTorch stack dump\n" << r.err;
}

// Followed by a size in bytes: the program cannot write a file past that size (util-linux's
// prlimit; SIGXFSZ ignored, so writes fail with EFBIG as they would with ENOSPC on a full disk).
const std::string kFileSizeLimit = "trap '' XFSZ; prlimit --fsize=";

TEST_F(CorruptFilesTest, AFullDiskStopsTheRunAndKeepsTheLastCheckpoint) {
  ASSERT_EQ(hrssm(train("120")).code, 0);
  const fs::path checkpoint = logdir_ / "checkpoint.pt";
  const std::string good = read_all(checkpoint);
  ASSERT_GT(good.size(), 1000000u);  // larger than the limit below
  // No file may grow past 1 MB (RLIMIT_FSIZE; writes fail with EFBIG, as on a full disk): metrics
  // lines and replay chunks (64 steps, 787 kB) fit, the checkpoint at 200 frames does not.
  ProgramResult r = hrssm(train("400"), kFileSizeLimit + "1000000");
  EXPECT_EQ(r.code, 74) << r.err;
  EXPECT_NE(r.err.find("error: cannot write '" + checkpoint.string() + "'"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("disk full?"), std::string::npos) << r.err;
  EXPECT_EQ(read_all(checkpoint), good);  // the previous checkpoint, untouched
  EXPECT_TRUE(find_temp_files(logdir_.string(), /*recursive=*/true).empty());
  // With room again it resumes from those 120 frames.
  r = hrssm(train("160"));
  EXPECT_EQ(r.code, 0) << r.err;
}

TEST_F(CorruptFilesTest, AFullDiskDuringTheReplaySaveKeepsTheLastCheckpoint) {
  ASSERT_EQ(hrssm(train("120")).code, 0);
  const fs::path checkpoint = logdir_ / "checkpoint.pt";
  const std::string good = read_all(checkpoint);
  const std::set<std::string> files = replay_files();
  // 64-step replay chunks (12 kB per step) cannot be written under a 128 kB limit.
  ProgramResult r = hrssm(train("400"), kFileSizeLimit + "128000");
  EXPECT_EQ(r.code, 74) << r.err;
  EXPECT_NE(r.err.find("chunk_"), std::string::npos) << r.err;
  EXPECT_EQ(read_all(checkpoint), good);
  EXPECT_EQ(replay_files(), files);  // the replay the checkpoint names, and nothing of the failed save
  EXPECT_EQ(hrssm("debug run-state --logdir " + logdir_.string()).code, 0);
}

// Every file under a final name in `dir` decodes completely, with the frame count of the file
// of that name in `complete` (a run that was not killed); hidden temporaries are skipped.
// Returns how many complete files there were.
int expect_only_complete_videos(const fs::path& dir, const std::map<std::string, size_t>& complete) {
  int found = 0;
  if (!fs::exists(dir)) return 0;
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string name = e.path().filename().string();
    if (is_temp_file_name(name)) continue;
    ++found;
    if (e.path().extension() == ".png") {
      EXPECT_NO_THROW(io::read_png(e.path().string())) << name;
      continue;
    }
    if (!complete.count(name)) {
      ADD_FAILURE() << "unexpected file " << name;
      continue;
    }
    io::VideoReader reader(e.path().string());
    EXPECT_EQ(reader.read_all().size(), complete.at(name)) << name << " is torn";
  }
  return found;
}

std::map<std::string, size_t> frame_counts(const fs::path& dir) {
  std::map<std::string, size_t> counts;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().extension() == ".mp4") counts[e.path().filename().string()] = io::VideoReader(e.path().string()).read_all().size();
  return counts;
}

TEST_F(CorruptFilesTest, SigkillDuringEvalVideoOrRenderLeavesNoTornFile) {
  HRSSM_SKIP_WITHOUT_MEDIA();
  ASSERT_EQ(hrssm(train("120")).code, 0);
  const std::string eval = "eval --logdir " + logdir_.string() + " --episodes 2 --envs 1 --threads 1 --video --video-dir ";
  const std::string render = "render --task cartpole_swingup --frames 120 --out ";
  // The kills fall at fractions of each command's own full run time, measured here: fixed delays
  // missed the end of a run that a quiet machine finished early (2 of 8 runs killed, once).
  const auto seconds_since = [](std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  };
  auto t0 = std::chrono::steady_clock::now();
  ASSERT_EQ(hrssm(eval + "eval_full").code, 0);
  const double eval_s = seconds_since(t0);
  t0 = std::chrono::steady_clock::now();
  ASSERT_EQ(hrssm(render + "render_full").code, 0);
  const double render_s = seconds_since(t0);
  const auto eval_counts = frame_counts(dir_ / "eval_full");
  const auto render_counts = frame_counts(dir_ / "render_full");
  ASSERT_EQ(eval_counts.size(), 2u);
  ASSERT_EQ(render_counts.size(), 1u);
  const auto kill_after = [](double seconds) {
    char buf[48];
    std::snprintf(buf, sizeof buf, "timeout -s KILL %.2f", std::max(0.2, seconds));
    return std::string(buf);
  };
  int killed = 0;
  for (const double fraction : {0.3, 0.5, 0.7, 0.85}) {
    const std::string tag = "_" + std::to_string(static_cast<int>(fraction * 100));
    const ProgramResult e = hrssm(eval + "eval" + tag, kill_after(fraction * eval_s));
    const ProgramResult r = hrssm(render + "render" + tag, kill_after(fraction * render_s));
    killed += (e.code == 137) + (r.code == 137);
    expect_only_complete_videos(dir_ / ("eval" + tag), eval_counts);
    expect_only_complete_videos(dir_ / ("render" + tag), render_counts);
  }
  EXPECT_GE(killed, 3) << "most runs must have been killed mid-way for this test to mean anything";
}

}  // namespace
}  // namespace hrssm
