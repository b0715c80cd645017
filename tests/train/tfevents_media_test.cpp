// Media summaries (image/GIF, text, hparams), read back from the event file's records.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cstring>
#include <filesystem>
#include <map>
#include <string>

#include "io/gif.h"
#include "support/gif_decoder.h"
#include "train/tfevents.h"

namespace hrssm::train {
namespace {

namespace fs = std::filesystem;

// A protobuf message as field number -> raw values (varints as numbers, the rest as bytes),
// decoded here independently of tfevents.cpp.
struct Fields {
  std::multimap<int, uint64_t> varints;
  std::multimap<int, std::string> bytes;
  std::string first(int field) const {
    auto it = bytes.find(field);
    return it == bytes.end() ? std::string() : it->second;
  }
};

Fields parse(const std::string& s) {
  Fields out;
  size_t pos = 0;
  auto varint = [&] {
    uint64_t v = 0;
    for (int shift = 0;; shift += 7) {
      const uint8_t b = static_cast<uint8_t>(s.at(pos++));
      v |= uint64_t(b & 0x7f) << shift;
      if (!(b & 0x80)) return v;
    }
  };
  while (pos < s.size()) {
    const uint64_t key = varint();
    const int field = static_cast<int>(key >> 3);
    switch (key & 7) {
      case 0: out.varints.emplace(field, varint()); break;
      case 1: out.bytes.emplace(field, s.substr(pos, 8)), pos += 8; break;
      case 2: {
        const size_t n = varint();
        out.bytes.emplace(field, s.substr(pos, n));
        pos += n;
        break;
      }
      case 5: out.bytes.emplace(field, s.substr(pos, 4)), pos += 4; break;
      default: throw std::runtime_error("bad wire type");
    }
  }
  return out;
}

double as_double(const std::string& b) {
  double v;
  std::memcpy(&v, b.data(), 8);
  return v;
}

fs::path fresh_dir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / (name + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

TEST(TfEventsMedia, ImageValueIsSummaryImageWithItsBytes) {
  TfEvent e;
  e.step = 7;
  e.images.push_back(TfImage{"eval/video", 2, 3, 3, "GIF"});
  const Fields event = parse(encode_event(e));
  const Fields value = parse(parse(event.first(5)).first(1));
  EXPECT_EQ(value.first(1), "eval/video");
  const Fields image = parse(value.first(4));
  EXPECT_EQ(image.varints.find(1)->second, 2u);  // height
  EXPECT_EQ(image.varints.find(2)->second, 3u);  // width
  EXPECT_EQ(image.varints.find(3)->second, 3u);  // colorspace RGB
  EXPECT_EQ(image.first(4), "GIF");
}

TEST(TfEventsMedia, GifImageTextAndHParamsReadBack) {
  const fs::path dir = fresh_dir("hrssm_tfevents_media");
  const int w = 8, h = 6;
  std::vector<std::vector<uint8_t>> frames;
  for (int k = 0; k < 4; ++k) {
    std::vector<uint8_t> f(size_t(w) * h * 3);
    for (int i = 0; i < w * h; ++i) io::gif_palette_color(static_cast<uint8_t>(i * 5 + k * 40), f.data() + 3 * i);
    frames.push_back(f);
  }
  std::string path;
  {
    TfEventWriter writer(dir.string());
    path = writer.path();
    writer.write_image(400, TfImage{"eval/episode", h, w, 3, io::encode_gif(frames, w, h)});
    writer.write_text(0, "config", "    seed: 3");
    HParamValue lr, agent, tb;
    lr.number = 3e-4;
    agent.kind = HParamValue::kString;
    agent.text = "hrssm";
    tb.kind = HParamValue::kBool;
    tb.flag = true;
    writer.write_hparams({{"model.lr", lr}, {"agent", agent}, {"run.tensorboard", tb}});
  }
  const auto events = read_tfevents(path);
  ASSERT_EQ(events.size(), 4u);  // the version event, then one per call

  ASSERT_EQ(events[1].images.size(), 1u);
  const TfImage& image = events[1].images[0];
  EXPECT_EQ(events[1].step, 400);
  EXPECT_EQ(image.tag, "eval/episode");
  EXPECT_EQ(image.width, w);
  EXPECT_EQ(image.height, h);
  const hrssm::testing::DecodedGif gif = hrssm::testing::decode_gif(image.encoded);
  ASSERT_EQ(gif.frames.size(), frames.size());
  for (size_t k = 0; k < frames.size(); ++k) EXPECT_EQ(gif.frames[k], frames[k]) << "frame " << k;

  ASSERT_EQ(events[2].tensors.size(), 1u);
  const TfTensor& text = events[2].tensors[0];
  EXPECT_EQ(text.tag, "config");
  EXPECT_EQ(text.plugin_name, "text");
  EXPECT_EQ(text.dtype, 7);  // DT_STRING
  ASSERT_EQ(text.string_val.size(), 1u);
  EXPECT_EQ(text.string_val[0], "    seed: 3");

  ASSERT_EQ(events[3].tensors.size(), 1u);
  const TfTensor& hp = events[3].tensors[0];
  EXPECT_EQ(hp.tag, "_hparams_/session_start_info");
  EXPECT_EQ(hp.plugin_name, "hparams");
  // HParamsPluginData: version 0 (absent), session_start_info = 3.
  const Fields data = parse(hp.plugin_content);
  EXPECT_TRUE(data.varints.empty());
  const Fields start = parse(data.first(3));
  EXPECT_NEAR(as_double(start.first(5)), events[3].wall_time, 1.0);  // start_time_secs
  std::map<std::string, Fields> hparams;  // map entries: key = 1, google.protobuf.Value = 2
  for (auto [it, end] = start.bytes.equal_range(1); it != end; ++it) {
    const Fields entry = parse(it->second);
    hparams[entry.first(1)] = parse(entry.first(2));
  }
  ASSERT_EQ(hparams.size(), 3u);
  EXPECT_DOUBLE_EQ(as_double(hparams["model.lr"].first(2)), 3e-4);  // number_value = 2
  EXPECT_EQ(hparams["agent"].first(3), "hrssm");                     // string_value = 3
  EXPECT_EQ(hparams["run.tensorboard"].varints.find(4)->second, 1u);  // bool_value = 4
  fs::remove_all(dir);
}

}  // namespace
}  // namespace hrssm::train
