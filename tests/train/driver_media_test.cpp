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
      EXPECT_GE(row["time/eval_media_seconds"].get<double>(), 0.0);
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
  ASSERT_EQ(gifs.size(), 3u);  // one per evaluation
  for (const auto& image : gifs) {
    EXPECT_EQ(image.tag, kEvalEpisodeTag);
    const auto gif = hrssm::testing::decode_gif(image.encoded);
    EXPECT_EQ(gif.width, 16);
    EXPECT_EQ(gif.height, 16);
    // cartpole_balance's debug episodes last 50 agent steps: the reset frame and one per step.
    EXPECT_EQ(gif.frames.size(), 51u);
  }
  ASSERT_EQ(tensors.size(), 2u);
  EXPECT_EQ(tensors[0].tag, kConfigTextTag);
  EXPECT_EQ(tensors[0].string_val.at(0), config_markdown(run.config));
  EXPECT_EQ(tensors[1].plugin_name, "hparams");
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
