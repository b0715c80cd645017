#include "train/logger.h"

#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

namespace hrssm::train {
namespace {

namespace fs = std::filesystem;

std::vector<nlohmann::json> read_jsonl(const std::string& path) {
  std::ifstream in(path);
  std::vector<nlohmann::json> out;
  for (std::string line; std::getline(in, line);) out.push_back(nlohmann::json::parse(line));
  return out;
}

TEST(Logger, JsonlAveragesSinceLastWrite) {
  const fs::path dir = fs::temp_directory_path() / "hrssm_logger_test";
  fs::remove_all(dir);
  {
    Logger log(dir.string(), /*tensorboard=*/true);
    log.scalar("loss", 1.0);
    log.scalar("loss", 2.0);
    log.scalar("loss", 6.0);
    log.scalar("return", 10.0);
    log.scalars({{"kl", torch::tensor(0.5)}, {"ent", torch::tensor(2.0f)}}, "model/");
    log.scalars({{"kl", torch::tensor(1.5)}}, "model/");
    log.write(5000);
    log.write(7000);  // nothing new: no line
    log.scalar("loss", 4.0);
    log.write(10000);
    EXPECT_EQ(log.last().at("loss"), 4.0);
    const auto events = read_tfevents(log.tensorboard_path());
    ASSERT_EQ(events.size(), 3u);  // version + two writes
    EXPECT_EQ(events[1].step, 5000);
    ASSERT_EQ(events[1].scalars.size(), 4u);
    EXPECT_EQ(events[1].scalars[0].first, "loss");
    EXPECT_FLOAT_EQ(events[1].scalars[0].second, 3.0f);
  }
  const auto lines = read_jsonl((dir / "metrics.jsonl").string());
  ASSERT_EQ(lines.size(), 2u);
  {
    std::ifstream in(dir / "metrics.jsonl");
    std::string raw;
    std::getline(in, raw);
    EXPECT_EQ(raw.rfind("{\"step\":5000,", 0), 0u) << raw;  // step comes first
  }
  EXPECT_EQ(lines[0]["step"], 5000);
  EXPECT_DOUBLE_EQ(lines[0]["loss"].get<double>(), 3.0);
  EXPECT_DOUBLE_EQ(lines[0]["return"].get<double>(), 10.0);
  EXPECT_DOUBLE_EQ(lines[0]["model/kl"].get<double>(), 1.0);
  EXPECT_DOUBLE_EQ(lines[0]["model/ent"].get<double>(), 2.0);
  EXPECT_EQ(lines[1]["step"], 10000);
  EXPECT_DOUBLE_EQ(lines[1]["loss"].get<double>(), 4.0);
  EXPECT_FALSE(lines[1].contains("return"));

  // A second logger on the same dir appends; without TensorBoard no new event file.
  const auto count_event_files = [&] {
    int n = 0;
    for (const auto& e : fs::directory_iterator(dir)) n += e.path().filename().string().rfind("events.out", 0) == 0;
    return n;
  };
  const int before = count_event_files();
  {
    Logger log(dir.string(), false);
    log.scalar("x", 1.0);
    log.write(1);
  }
  EXPECT_EQ(read_jsonl((dir / "metrics.jsonl").string()).size(), 3u);
  EXPECT_EQ(count_event_files(), before);
}

TEST(Logger, ARowTornByAKillDoesNotSwallowTheNextOne) {
  const fs::path dir = fs::temp_directory_path() / ("hrssm_logger_torn_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::ofstream(dir / "metrics.jsonl") << "{\"step\": 1, \"x\": 1}\n{\"step\": 2, \"x\"";  // killed mid-row
  {
    Logger log(dir.string(), false);
    log.scalar("x", 3.0);
    log.write(3);
  }
  std::ifstream in(dir / "metrics.jsonl");
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  ASSERT_EQ(lines.size(), 3u);
  EXPECT_EQ(lines[1], "{\"step\": 2, \"x\"");
  EXPECT_EQ(lines[2], "{\"step\":3,\"x\":3.0}");
  fs::remove_all(dir);
}

TEST(Logger, ProgressLineFormat) {
  EXPECT_EQ(ProgressLine::format(250000, 1000000, 312.4, 3723.0, {{"return", 12.345}}),
            "[ 25.0%] 250000/1000000 frames | 312 fps | ETA 1h02m03s | return 12.35");
  EXPECT_EQ(format_duration(65), "1m05s");
  EXPECT_EQ(format_duration(9.4), "9s");
  EXPECT_EQ(format_duration(-1), "?");
  ProgressLine p(1000);
  const std::string first = p.line(10);
  EXPECT_NE(first.find("10/1000 frames"), std::string::npos);
}

}  // namespace
}  // namespace hrssm::train
