#include "train/run_media.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "common/error.h"
#include "io/gif.h"

namespace hrssm::train {

EpisodeFrames::EpisodeFrames(int width, int height, size_t max_frames)
    : width_(width), height_(height), max_frames_(max_frames) {
  if (width < 1 || height < 1) throw std::logic_error("EpisodeFrames: empty frame size");
}

void EpisodeFrames::add(const uint8_t* rgb) {
  if (frames_.size() >= max_frames_) return;
  frames_.emplace_back(rgb, rgb + static_cast<size_t>(width_) * height_ * 3);
}

void EpisodeFrames::add_action(const float* action, int64_t dim) {
  if (actions_.size() >= max_frames_) return;
  actions_.emplace_back(action, action + dim);
}

namespace {

TfImage gif_image(const std::vector<std::vector<uint8_t>>& frames, int width, int height, double fps,
                  const std::string& tag) {
  io::GifOptions options;
  options.delay_centiseconds = std::max(2, static_cast<int>(std::lround(100.0 / std::max(fps, 1e-3))));
  TfImage image;
  image.tag = tag;
  image.width = width;
  image.height = height;
  image.encoded = io::encode_gif(frames, width, height, options);
  return image;
}

}  // namespace

TfImage episode_gif(const EpisodeFrames& episode, double fps, const std::string& tag) {
  return gif_image(episode.frames(), episode.width(), episode.height(), fps, tag);
}

TfImage video_gif(const torch::Tensor& frames, double fps, const std::string& tag) {
  const torch::Tensor f = frames.to(torch::kCPU, torch::kUInt8).contiguous();
  TORCH_CHECK(f.dim() == 4 && f.size(3) == 3, "video_gif: frames must be (T, H, W, 3)");
  const int height = static_cast<int>(f.size(1)), width = static_cast<int>(f.size(2));
  const size_t bytes = static_cast<size_t>(height) * width * 3;
  std::vector<std::vector<uint8_t>> out;
  out.reserve(static_cast<size_t>(f.size(0)));
  for (int64_t t = 0; t < f.size(0); ++t) {
    const uint8_t* p = f[t].data_ptr<uint8_t>();
    out.emplace_back(p, p + bytes);
  }
  return gif_image(out, width, height, fps, tag);
}

std::string config_markdown(const Config& config) {
  std::istringstream in(config.to_yaml());
  std::string out, line;
  while (std::getline(in, line)) out += "    " + line + "\n";  // four spaces: a Markdown code block
  return out;
}

std::vector<std::pair<std::string, HParamValue>> config_hparams(const Config& config) {
  std::vector<std::pair<std::string, HParamValue>> out;
  for (const std::string& key : config.keys()) {
    const ConfigValue& v = config.value(key);
    HParamValue h;
    switch (v.kind) {
      case ConfigValue::Kind::Int: h.number = static_cast<double>(v.int_value); break;
      case ConfigValue::Kind::Float: h.number = v.float_value; break;
      case ConfigValue::Kind::Bool:
        h.kind = HParamValue::kBool;
        h.flag = v.bool_value;
        break;
      case ConfigValue::Kind::String:
        h.kind = HParamValue::kString;
        h.text = v.string_value;
        break;
      case ConfigValue::Kind::List:
        h.kind = HParamValue::kString;
        h.text = v.to_yaml();
        break;
    }
    out.emplace_back(key, h);
  }
  return out;
}

void write_run_start_media(TfEventWriter& writer, const Config& config) {
  writer.write_text(0, kConfigTextTag, config_markdown(config));
  writer.write_hparams(config_hparams(config));
  writer.flush();
}

}  // namespace hrssm::train
