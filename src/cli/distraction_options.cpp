#include "cli/distraction_options.h"

namespace hrssm::cli {

void add_distraction_options(CLI::App& sub, DistractionOptions& o, bool with_eval_flags) {
  std::string modes;
  for (const auto& m : distract::distraction_modes()) modes += (modes.empty() ? "" : ", ") + m;
  sub.add_option("--distraction", o.mode, "Distraction of the training envs (default: config key `distraction`): " + modes);
  if (with_eval_flags)
    sub.add_option("--eval-distraction", o.eval_mode, "Distraction of the evaluation envs (default: the training one)");
  sub.add_option("--distraction-source", o.source,
                 "Frames for video/video_easy/video_hard/distracting_cs/images: a video, an image, a folder, "
                 "or procedural[:K] (built-in generated frames)")
      ->capture_default_str();
  if (with_eval_flags)
    sub.add_option("--eval-distraction-source", o.eval_source, "Evaluation source (default: the training source)");
  sub.add_flag("--distraction-color", o.color, "video mode: colour frames instead of grey");
  sub.add_option("--distraction-key", o.key, "Background rule: segmentation, blue or green (default: the mode's)");
  sub.add_option("--distraction-playback", o.playback, "stream, episode or sequence (default: the mode's)");
  sub.add_option("--difficulty", o.difficulty,
                 "camera/distracting_cs scale: easy (0.1), medium, hard or a number in (0, 1] "
                 "(default: config distracting_cs_intensity)");
  sub.add_option("--distraction-frames", o.frames, "video stream bank size (default: config total_frames)");
  sub.add_option("--dcs-videos", o.dcs_videos, "distracting_cs: use the first N clips (0 = from the difficulty)")
      ->capture_default_str();
  sub.add_option("--dcs-sky-size", o.sky_size, "distracting_cs sky texture side in pixels")->capture_default_str();
  sub.add_option("--distraction-cache-mb", o.cache_mb, "Decoded-clip cache bound per source (MiB)")
      ->capture_default_str();
}

distract::DistractionSpec train_distraction(const DistractionOptions& o, const std::string& config_mode,
                                            double config_difficulty, int config_frames, int width, int height) {
  distract::DistractionSpec s;
  s.mode = distract::parse_mode(o.mode.empty() ? config_mode : o.mode);
  s.source = o.source;
  s.color = o.color;
  s.key = o.key;
  s.playback = o.playback;
  s.difficulty = o.difficulty.empty() ? config_difficulty : distract::parse_difficulty(o.difficulty);
  s.width = width;
  s.height = height;
  s.total_frames = o.frames > 0 ? o.frames : config_frames;
  s.dcs_videos = o.dcs_videos;
  s.sky_size = o.sky_size;
  s.cache_mb = static_cast<size_t>(o.cache_mb);
  distract::validate(s);
  return s;
}

distract::DistractionSpec eval_distraction(const DistractionOptions& o, const distract::DistractionSpec& train) {
  distract::DistractionSpec s = distract::eval_spec(train, o.eval_mode, o.eval_source);
  distract::validate(s);
  return s;
}

}  // namespace hrssm::cli
