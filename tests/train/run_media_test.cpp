#include "train/run_media.h"

#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <sstream>

#include "io/gif.h"
#include "support/gif_decoder.h"

namespace hrssm::train {
namespace {

namespace fs = std::filesystem;

TEST(RunMedia, EpisodeGifHoldsTheFramesAtTheirRate) {
  const int w = 6, h = 4;
  EpisodeFrames episode(w, h, /*max_frames=*/3);
  std::vector<std::vector<uint8_t>> sent;
  for (int k = 0; k < 5; ++k) {
    std::vector<uint8_t> f(size_t(w) * h * 3);
    for (int i = 0; i < w * h; ++i) io::gif_palette_color(static_cast<uint8_t>(17 * k + i), f.data() + 3 * i);
    episode.add(f.data());
    sent.push_back(f);
  }
  ASSERT_EQ(episode.frames().size(), 3u);  // capped
  const TfImage image = episode_gif(episode, /*fps=*/20.0);
  EXPECT_EQ(image.tag, kEvalEpisodeTag);
  EXPECT_EQ(image.width, w);
  EXPECT_EQ(image.height, h);
  const auto gif = hrssm::testing::decode_gif(image.encoded);
  ASSERT_EQ(gif.frames.size(), 3u);
  for (int k = 0; k < 3; ++k) {
    EXPECT_EQ(gif.frames[k], sent[k]);
    EXPECT_EQ(gif.delays[k], 5);  // 1/20 s
  }
}

TEST(RunMedia, ConfigTextAndHParamsCoverEveryKey) {
  Config config = Config::load({"debug"});
  config.set("seed", int64_t{41});
  const std::string markdown = config_markdown(config);
  // Every line is indented four spaces (a Markdown code block) and the YAML loads back.
  std::istringstream in(markdown);
  std::string line, yaml;
  while (std::getline(in, line)) {
    ASSERT_EQ(line.rfind("    ", 0), 0u) << line;
    yaml += line.substr(4) + "\n";
  }
  EXPECT_EQ(Config::from_yaml_text(yaml), config);

  const auto hparams = config_hparams(config);
  ASSERT_EQ(hparams.size(), config.keys().size());
  for (const auto& [name, value] : hparams) {
    if (name == "seed") {
      EXPECT_EQ(value.number, 41.0);
    } else if (name == "run.tensorboard") {
      EXPECT_EQ(value.kind, HParamValue::kBool);
    } else if (name == "agent") {
      EXPECT_EQ(value.kind, HParamValue::kString);
      EXPECT_EQ(value.text, config.get<std::string>("agent"));
    }
  }

  const fs::path dir = fs::temp_directory_path() / ("hrssm_run_media_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  std::string path;
  {
    TfEventWriter writer(dir.string());
    path = writer.path();
    write_run_start_media(writer, config);
  }
  const auto events = read_tfevents(path);
  ASSERT_EQ(events.size(), 3u);
  ASSERT_EQ(events[1].tensors.size(), 1u);
  EXPECT_EQ(events[1].tensors[0].tag, kConfigTextTag);
  EXPECT_EQ(events[1].tensors[0].string_val.at(0), markdown);
  ASSERT_EQ(events[2].tensors.size(), 1u);
  EXPECT_EQ(events[2].tensors[0].plugin_name, "hparams");
  fs::remove_all(dir);
}

}  // namespace
}  // namespace hrssm::train
