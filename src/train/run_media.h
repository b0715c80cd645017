// TensorBoard media of a training run (run.tensorboard_media): one eval episode as an animated
// GIF (the observation the agent sees, distraction included), the world model's videos every
// run.video_pred_every frames (world/video_pred.h), the resolved config as text and the run's
// hyperparameters for the hparams plugin. Tags: docs/commands.md.
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include <torch/torch.h>

#include "common/config.h"
#include "train/tfevents.h"

namespace hrssm::train {

inline constexpr const char* kEvalEpisodeTag = "eval/episode";
inline constexpr const char* kConfigTextTag = "config";
inline constexpr const char* kVideoPredTag = "train/video_pred";
inline constexpr const char* kMaskedInputsTag = "train/masked_inputs";

inline constexpr const char* kEvalSaliencyTag = "eval/saliency";
// The Grad-CAM snapshot keeps every few frames of the episode (train/saliency.h): a slow GIF.
inline constexpr double kSaliencySnapshotFps = 5.0;

// The RGB frames (HWC) of one episode, at most max_frames of them (later ones are dropped), and
// the raw action taken after each (as many, for the Grad-CAM snapshot's replay).
class EpisodeFrames {
 public:
  EpisodeFrames(int width, int height, size_t max_frames = 2000);
  void add(const uint8_t* rgb);
  void add_action(const float* action, int64_t dim);
  const std::vector<std::vector<uint8_t>>& frames() const { return frames_; }
  const std::vector<std::vector<float>>& actions() const { return actions_; }
  int width() const { return width_; }
  int height() const { return height_; }

 private:
  int width_, height_;
  size_t max_frames_;
  std::vector<std::vector<uint8_t>> frames_;
  std::vector<std::vector<float>> actions_;
};

// The episode as a GIF image summary value (frame delay from fps, rounded to GIF's 1/100 s).
TfImage episode_gif(const EpisodeFrames& episode, double fps, const std::string& tag = kEvalEpisodeTag);

// uint8 frames (T, H, W, 3) as a GIF image summary value (world/video_pred.h's videos).
TfImage video_gif(const torch::Tensor& frames, double fps, const std::string& tag);

// config.yaml as Markdown: a code block, so that TensorBoard keeps its indentation.
std::string config_markdown(const Config& config);
// Every key of the config as an hparam: numbers, bools and strings as such, lists as their YAML.
std::vector<std::pair<std::string, HParamValue>> config_hparams(const Config& config);

// What a run writes once at its start: the config text and the hparams session.
void write_run_start_media(TfEventWriter& writer, const Config& config);

}  // namespace hrssm::train
