// A debug run's machine metrics in every log row and its TensorBoard media (eval GIF, config
// text, hparams), read back from metrics.jsonl and the event records; none with media off.
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <map>
#include <fstream>
#include <nlohmann/json.hpp>

#include "support/driver_run.h"
#include "support/gif_decoder.h"
#include "train/run_media.h"
#include "train/tfevents.h"

namespace hrssm::train {
namespace {

namespace fs = std::filesystem;

std::vector<nlohmann::json> metric_rows(const fs::path& logdir) {
  std::vector<nlohmann::json> rows;
  std::ifstream in(logdir / "metrics.jsonl");
  std::string line;
  while (std::getline(in, line))
    if (!line.empty()) rows.push_back(nlohmann::json::parse(line));
  return rows;
}

// Each logged value of `without` other than timings equals `with`'s, row by row.
void expect_equal_values_but_timings(const std::vector<nlohmann::json>& with,
                                     const std::vector<nlohmann::json>& without) {
  ASSERT_EQ(with.size(), without.size());
  for (size_t r = 0; r < with.size(); ++r) {
    for (const auto& [key, value] : without[r].items()) {
      const bool timing = key.rfind("time/", 0) == 0 || key.rfind("machine/", 0) == 0 ||
                          key.find("seconds") != std::string::npos || key == "fps";
      if (!timing) {
        EXPECT_EQ(with[r].at(key), value) << "row " << r << " " << key;
      }
    }
  }
}

std::vector<TfEvent> events_of(const fs::path& logdir) {
  for (const auto& entry : fs::directory_iterator(logdir))
    if (entry.path().filename().string().rfind("events.out.tfevents.", 0) == 0) return read_tfevents(entry.path().string());
  ADD_FAILURE() << "no event file in " << logdir;
  return {};
}

class DriverMedia : public ::testing::Test {
 protected:
  void SetUp() override {
    logdir_ = fs::temp_directory_path() / ("hrssm_driver_media_test_" + std::to_string(::getpid()));
    fs::remove_all(logdir_);
  }
  void TearDown() override { fs::remove_all(logdir_); }
  fs::path logdir_;
};

TEST_F(DriverMedia, EveryRowHasMachineMetricsAndEveryEvalAGif) {
  DriverRun run(400, logdir_, "dreamerv3", {"tensorboard=true"});
  const auto start = std::chrono::steady_clock::now();
  ASSERT_EQ(run.driver->run(), 0);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const auto rows = metric_rows(logdir_);
  int evals = 0;
  std::map<std::string, double> totals;  // seconds over the whole run
  for (const auto& row : rows) {
    ASSERT_TRUE(row.contains("machine/rss_mib")) << row.dump();
    EXPECT_GT(row["machine/rss_mib"].get<double>(), 10.0);
    EXPECT_GE(row["machine/peak_rss_mib"].get<double>(), row["machine/rss_mib"].get<double>());
    EXPECT_GE(row["machine/cpu_percent"].get<double>(), 0.0);
    EXPECT_GT(row["machine/replay_mib"].get<double>(), 0.0);
    // The sections and the rest make up the interval.
    double parts = 0.0;
    for (const char* s : {"env", "act", "train", "eval", "checkpoint", "other"}) {
      const std::string name = "time/" + std::string(s) + "_seconds";
      parts += row[name].get<double>();
      totals[name] += row[name].get<double>();
    }
    EXPECT_NEAR(parts, row["time/interval_seconds"].get<double>(), 1e-6);
    totals["interval"] += row["time/interval_seconds"].get<double>();
    if (row.contains("eval_return")) {
      ++evals;
      EXPECT_GT(row["time/eval_seconds"].get<double>(), 0.0);
      EXPECT_GE(row["time/eval_media_seconds"].get<double>(), row["time/eval_saliency_seconds"].get<double>());
      EXPECT_GT(row["time/eval_saliency_seconds"].get<double>(), 0.0);
    }
  }
  // The rows' intervals tile the run from its start to the last row (the final checkpoint after
  // it is the only part left out), and each part of the loop took time.
  EXPECT_LE(totals["interval"], wall);
  EXPECT_GT(totals["interval"], 0.5 * wall);
  for (const char* s : {"env", "act", "train", "eval", "checkpoint"})
    EXPECT_GT(totals["time/" + std::string(s) + "_seconds"], 0.0) << s;
  EXPECT_EQ(evals, 3);

  std::vector<TfImage> gifs;
  std::vector<TfTensor> tensors;
  for (const auto& e : events_of(logdir_)) {
    gifs.insert(gifs.end(), e.images.begin(), e.images.end());
    tensors.insert(tensors.end(), e.tensors.begin(), e.tensors.end());
  }
  ASSERT_EQ(gifs.size(), 6u);  // per evaluation: the episode and its Grad-CAM snapshot
  for (size_t k = 0; k < gifs.size(); ++k) {
    const auto gif = hrssm::testing::decode_gif(gifs[k].encoded);
    if (k % 2 == 0) {
      EXPECT_EQ(gifs[k].tag, kEvalEpisodeTag);
      EXPECT_EQ(gif.width, 16);
      EXPECT_EQ(gif.height, 16);
      // cartpole_balance's debug episodes last 50 agent steps: the reset frame and one per step.
      EXPECT_EQ(gif.frames.size(), 51u);
    } else {
      EXPECT_EQ(gifs[k].tag, kEvalSaliencyTag);
      EXPECT_EQ(gif.width, 32);  // overlays at twice the observation's size
      EXPECT_EQ(gif.height, 32);
      EXPECT_EQ(gif.frames.size(), 50u);  // a map for each of the 50 frames an action followed
    }
  }
  ASSERT_EQ(tensors.size(), 2u);
  EXPECT_EQ(tensors[0].tag, kConfigTextTag);
  EXPECT_EQ(tensors[0].string_val.at(0), config_markdown(run.config));
  EXPECT_EQ(tensors[1].plugin_name, "hparams");
}

// The world model's videos every run.video_pred_every frames: the open-loop prediction of a
// decoder agent (truth / model / error) and the masked inputs of a masking one (raw / masked),
// batch_size (2) sequences of batch_length (8) frames side by side.
TEST_F(DriverMedia, WorldModelVideosEveryVideoPredEveryFrames) {
  for (const std::string agent : {"dreamerv3", "hrssm"}) {
    SCOPED_TRACE(agent);
    fs::remove_all(logdir_);
    DriverRun run(400, logdir_, agent, {"tensorboard=true", "run.video_pred_every=100"});
    ASSERT_EQ(run.driver->run(), 0);
    const std::string tag = agent == "hrssm" ? kMaskedInputsTag : kVideoPredTag;
    const int bands = agent == "hrssm" ? 2 : 3;
    std::vector<int64_t> steps;
    for (const auto& e : events_of(logdir_))
      for (const auto& image : e.images) {
        if (image.tag == kEvalEpisodeTag || image.tag == kEvalSaliencyTag) continue;
        EXPECT_EQ(image.tag, tag);
        const auto gif = hrssm::testing::decode_gif(image.encoded);
        EXPECT_EQ(gif.width, 2 * 16);
        EXPECT_EQ(gif.height, bands * 16);
        EXPECT_EQ(gif.frames.size(), 8u);
        steps.push_back(e.step);
      }
    // Training starts at the end of the prefill (50 policy steps = 100 frames); the loop ends at
    // 400 frames before another step.
    EXPECT_EQ(steps, (std::vector<int64_t>{100, 200, 300}));
    bool timed = false;
    for (const auto& row : metric_rows(logdir_)) timed = timed || row.contains("time/video_pred_seconds");
    EXPECT_TRUE(timed);
    // The videos draw no random number: without them the run logs the same values.
    const fs::path off_dir = logdir_ / "off";
    DriverRun off(400, off_dir, agent, {"tensorboard=true", "run.video_pred_every=0"});
    ASSERT_EQ(off.driver->run(), 0);
    expect_equal_values_but_timings(metric_rows(logdir_), metric_rows(off_dir));
  }
}

// The eval GIF and the Grad-CAM snapshot keep no random number: with media off the run logs the
// same values (both are written at each of the three evaluations).
TEST_F(DriverMedia, EvalMediaLeaveTheRunsValuesAlone) {
  DriverRun on(400, logdir_, "hrssm", {"tensorboard=true"});
  ASSERT_EQ(on.driver->run(), 0);
  const fs::path off_dir = logdir_ / "off";
  DriverRun off(400, off_dir, "hrssm", {"tensorboard=true", "run.tensorboard_media=false"});
  ASSERT_EQ(off.driver->run(), 0);
  const auto with = metric_rows(logdir_);
  expect_equal_values_but_timings(with, metric_rows(off_dir));
  int evals = 0;
  for (const auto& row : with) evals += row.contains("eval_return");
  EXPECT_EQ(evals, 3);
}

TEST_F(DriverMedia, MediaOffWritesScalarsOnly) {
  DriverRun run(200, logdir_, "dreamerv3", {"tensorboard=true", "run.tensorboard_media=false"});
  ASSERT_EQ(run.driver->run(), 0);
  size_t scalars = 0;
  for (const auto& e : events_of(logdir_)) {
    EXPECT_TRUE(e.images.empty());
    EXPECT_TRUE(e.tensors.empty());
    scalars += e.scalars.size();
  }
  EXPECT_GT(scalars, 0u);
  for (const auto& row : metric_rows(logdir_)) {
    EXPECT_TRUE(row.contains("machine/rss_mib"));
    EXPECT_FALSE(row.contains("time/eval_media_seconds"));
  }
}

}  // namespace
}  // namespace hrssm::train
