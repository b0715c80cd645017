// DistractionSpec: which distraction a run uses (for training and, separately, for evaluation),
// and make_distraction(): the VisualHook that implements it on an Env.
//
// ---- Options (for the CLI and the README) --------------------------------------------------
//  --distraction MODE            training distraction (default none). MODE:
//      none            no distraction
//      video           natural-video background (DBC-style distracted DMC, docs/tasks.md §5a):
//                      background pixels replaced by frames of the source, grey by default
//      color_easy      DMC-GB colour presets per episode (floor, body material, sky), easy table
//      color_hard      the same with the hard table
//      video_easy      DMC-GB green-screen sky replaced by colour video (floor kept)
//      video_hard      DMC-GB green-screen sky and floor replaced by colour video
//      camera          Distracting Control Suite camera distraction only (pose/roll random
//                      walk, zoom); `sensor_cs` is accepted as an alias
//      distracting_cs  DCS colour + sky-texture video (with floor alpha) + camera
//      images          a random still image of the source per episode as background
//  --eval-distraction MODE       evaluation distraction (default: the training one)
//  --distraction-source PATH     frames for video/video_easy/video_hard/distracting_cs/images:
//                      a video file (mp4 mkv avi webm mov), an image (png jpg jpeg), or a folder of
//                      them; in a folder each video is one clip, the images directly in it form
//                      one clip (sorted by name), each sub-folder of images is one clip (DAVIS
//                      layout). For `images` every image is its own still. "procedural" or
//                      "procedural:K" (default "procedural"): the built-in generated source,
//                      content family K, no files needed.
//  --eval-distraction-source PATH  evaluation source (default: the training source)
//  --distraction-color           video mode: colour frames instead of grey (other modes are always
//                      colour, like their references)
//  --distraction-key RULE        background rule for video, images, video_easy/hard:
//                      segmentation (default for video and images: sky and floor geoms from the
//                      segmentation render; never leaks into the agent), blue (the reference rule
//                      of video: B > G and B > R), green (default for video_easy/hard: HSV key)
//  --distraction-playback P      stream (default for video: a 1000-frame bank played continuously
//                      across episodes, the reference), episode (a random clip from a random start
//                      every episode; default for distracting_cs and images), sequence (default
//                      for video_easy/hard: episode k plays clip k mod n from frame 0, the reference)
//  --difficulty D                camera and distracting_cs scale: easy (0.1, the HRSSM setting and
//                      the default), medium (0.2), hard (0.3) or a number in (0, 1]
//  --distraction-frames N        video stream bank size (default 1000)
//  --dcs-videos N                distracting_cs: use the first N clips (default from the
//                      difficulty: 2 below 0.1, 4 at 0.1, 6 at 0.15, 8 at 0.2, all from 0.3)
//  --dcs-sky-size N              distracting_cs sky texture side in pixels (default 256; the
//                      reference uses 800, which costs more memory and upload time)
//  --distraction-cache-mb N      decoded-clip cache bound per source (default 512)
// The observation size (width, height) is not a flag: the caller copies it from the env config.
// Every random choice comes from the seed given to make_distraction (and Env::reset(seed)).
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "common/config.h"
#include "env/task.h"
#include "env/visual_hook.h"

namespace hrssm::distract {

// Field defaults are those of the config's `distraction` and `env` blocks (configs/configs.yaml).
struct DistractionSpec {
  std::string mode = config_default<std::string>("distraction.mode");
  std::string source = config_default<std::string>("distraction.source");
  bool color = config_default<bool>("distraction.color");
  std::string key = config_default<std::string>("distraction.key");            // "" = the mode's default
  std::string playback = config_default<std::string>("distraction.playback");  // "" = the mode's default
  double difficulty = config_default<double>("distraction.difficulty");
  int width = config_default<std::vector<int>>("env.size").at(1);
  int height = config_default<std::vector<int>>("env.size").at(0);
  int total_frames = config_default<int>("distraction.frames");
  int dcs_videos = config_default<int>("distraction.dcs_videos");  // 0 = from difficulty
  int sky_size = config_default<int>("distraction.sky_size");
  size_t cache_mb = static_cast<size_t>(config_default<int64_t>("distraction.cache_mb"));
};

// The training and evaluation specs of a run: the config's `distraction` block (eval_mode and
// eval_source "" = the training ones) at the `env.size` image size, both validated.
struct RunDistractions {
  DistractionSpec train, eval;
};
RunDistractions distractions_from_config(const Config& config);

// The mode names above, in order.
const std::vector<std::string>& distraction_modes();
// Canonical mode name ("sensor_cs" -> "camera"); UsageError naming the bad value otherwise.
std::string parse_mode(const std::string& mode);
// easy/medium/hard or a number in (0, 1]; UsageError otherwise.
double parse_difficulty(const std::string& text);
// Checks every field (mode, key, playback, difficulty, sizes); UsageError naming the bad one.
void validate(const DistractionSpec& spec);

// The evaluation spec: the training spec with the mode and/or source replaced when given
// (empty string = keep the training value). A training playback the evaluation mode lacks
// (stream outside video, sequence outside video_easy/hard) becomes the mode's default.
DistractionSpec eval_spec(const DistractionSpec& train, const std::string& eval_mode,
                          const std::string& eval_source);

// Effective key / playback names after the mode defaults.
std::string effective_key(const DistractionSpec& spec);
std::string effective_playback(const DistractionSpec& spec);
// Clips distracting_cs uses at a difficulty (0 = all), as the DMC-GB port.
int dcs_video_count(double difficulty);
// One line for logs: "video(source=..., key=segmentation, playback=stream, gray)".
std::string describe(const DistractionSpec& spec);

// The hook for `spec` on `task` (null for mode none). Validates the spec and the task (camera and
// distracting_cs need a task with TaskTraits::dcs) and
// opens the source (missing/empty/undecodable sources are UsageErrors naming the path).
std::unique_ptr<env::VisualHook> make_distraction(const DistractionSpec& spec, const env::Task& task,
                                                  uint64_t seed);

}  // namespace hrssm::distract
