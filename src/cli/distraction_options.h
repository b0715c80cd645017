// Command-line flags of the distraction layer (see distract/spec.h for their meaning), shared
// by `hrssm train` and `hrssm eval`.
#pragma once

#include <string>

#include <CLI/CLI.hpp>

#include "distract/spec.h"

namespace hrssm::cli {

struct DistractionOptions {
  std::string mode;        // "" = the config's `distraction` key (train) / the training mode (eval)
  std::string eval_mode;   // "" = the training mode
  std::string source = "procedural";
  std::string eval_source;  // "" = the training source
  bool color = false;
  std::string key, playback, difficulty;  // "" = defaults (difficulty: config distracting_cs_intensity)
  int frames = 0;          // 0 = config total_frames
  int dcs_videos = 0;
  int sky_size = 256;
  int cache_mb = 512;
};

// Adds --distraction --eval-distraction --distraction-source --eval-distraction-source
// --distraction-color --distraction-key --distraction-playback --difficulty --distraction-frames
// --dcs-videos --dcs-sky-size --distraction-cache-mb.
void add_distraction_options(CLI::App& sub, DistractionOptions& o, bool with_eval_flags = true);

// The training spec: flags over the config's distraction / distracting_cs_intensity /
// total_frames defaults; image size from the env. Validated (UsageError naming the bad value).
distract::DistractionSpec train_distraction(const DistractionOptions& o, const std::string& config_mode,
                                            double config_difficulty, int config_frames, int width, int height);
// The evaluation spec derived from the training one (--eval-distraction, --eval-distraction-source).
distract::DistractionSpec eval_distraction(const DistractionOptions& o, const distract::DistractionSpec& train);

}  // namespace hrssm::cli
