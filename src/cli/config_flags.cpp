#include "cli/config_flags.h"

#include "distract/spec.h"

namespace hrssm::cli {
namespace {

std::string default_text(const std::string& key) {
  const std::string text = config_defaults().value(key).to_yaml();
  return text == "\"\"" ? "empty" : text;
}

std::string described(const std::string& help, const std::string& key) {
  return help + " [config " + key + ", default " + default_text(key) + "]";
}

}  // namespace

void ConfigFlags::add(CLI::App& sub, const std::string& flag, const std::string& key, const std::string& help,
                      std::function<std::string(const std::string&)> convert) {
  config_defaults().resolve(key);  // a flag must name a real key
  sub.add_option_function<std::string>(
      flag,
      [this, key, convert](const std::string& v) { overrides_.push_back(key + "=" + (convert ? convert(v) : v)); },
      described(help, key));
}

void ConfigFlags::add_switch(CLI::App& sub, const std::string& flag, const std::string& key, const std::string& value,
                             const std::string& help) {
  config_defaults().resolve(key);
  sub.add_flag_function(flag, [this, key, value](int64_t) { overrides_.push_back(key + "=" + value); },
                        described(help, key));
}

ConfigChanges apply_overrides(Config& config, const std::vector<std::string>& overrides) {
  ConfigChanges changed;
  for (const auto& assignment : overrides) {
    const std::string name = assignment.substr(0, assignment.find('='));
    std::vector<std::string> before;
    for (const auto& key : config.resolve(name)) before.push_back(config.value(key).to_yaml());
    const std::vector<std::string> keys = config.apply_override(assignment);
    for (size_t i = 0; i < keys.size(); ++i) {
      const std::string now = config.value(keys[i]).to_yaml();
      if (now != before[i]) changed.push_back({keys[i], {before[i], now}});
    }
  }
  return changed;
}

void add_run_flags(CLI::App& sub, ConfigFlags& flags) {
  flags.add(sub, "--agent", "agent", "Agent: hrssm, an ablation (hrssm-nomask, hrssm-nobisim, ...), dreamerv3");
  flags.add(sub, "--task", "task", "Task, e.g. walker_walk or dmc_cartpole_swingup (see `hrssm tasks`)");
  flags.add(sub, "--steps", "run.steps", "Env frames to train for");
  flags.add(sub, "--seed", "seed", "Run seed: every random stream derives from it");
}

void add_device_flags(CLI::App& sub, ConfigFlags& flags) {
  flags.add(sub, "--device", "device", "auto (cuda when available), cpu, cuda or cuda:N");
  flags.add(sub, "--threads", "threads", "LibTorch intra-op threads (0 = the number of hardware cores)");
  flags.add(sub, "--gl", "env.gl", "OpenGL backend for offscreen rendering: auto (EGL on a GPU, else OSMesa), osmesa, egl");
}

void add_render_flags(CLI::App& sub, ConfigFlags& flags) {
  flags.add(sub, "--camera", "env.camera", "Camera id to render (-1 = the task's own)");
  flags.add(sub, "--quality", "env.quality",
            "fast: offscreen buffer of the image size, no MSAA; reference: dm_control's 640x480 buffer with 4x MSAA");
  flags.add_switch(sub, "--no-shadows", "env.shadows", "false", "Render without shadows");
}

void add_distraction_flags(CLI::App& sub, ConfigFlags& flags, bool eval_flags, bool for_evaluation) {
  std::string modes;
  for (const auto& m : distract::distraction_modes()) modes += (modes.empty() ? "" : ", ") + m;
  const auto canonical_mode = [](const std::string& m) { return distract::parse_mode(m); };
  if (for_evaluation) {
    flags.add(sub, "--distraction", "distraction.eval_mode", "Distraction to evaluate under: " + modes, canonical_mode);
    flags.add(sub, "--distraction-source", "distraction.eval_source",
              "Frames of that distraction (a video, an image, a folder, or procedural[:K])");
  } else {
    flags.add(sub, "--distraction", "distraction.mode", "Distraction of the training envs: " + modes, canonical_mode);
    flags.add(sub, "--distraction-source", "distraction.source",
              "Frames for video/video_easy/video_hard/distracting_cs/images: a video, an image, a folder, "
              "or procedural[:K] (built-in generated frames)");
  }
  if (eval_flags) {
    flags.add(sub, "--eval-distraction", "distraction.eval_mode",
              "Distraction of the evaluation envs (empty = the training one)", canonical_mode);
    flags.add(sub, "--eval-distraction-source", "distraction.eval_source", "Evaluation source (empty = the training one)");
  }
  flags.add_switch(sub, "--distraction-color", "distraction.color", "true", "video mode: colour frames instead of grey");
  flags.add(sub, "--distraction-key", "distraction.key", "Background rule: segmentation, blue or green (empty = the mode's)");
  flags.add(sub, "--distraction-playback", "distraction.playback", "stream, episode or sequence (empty = the mode's)");
  flags.add(sub, "--difficulty", "distraction.difficulty",
            "camera/distracting_cs scale: easy (0.1), medium (0.2), hard (0.3) or a number in (0, 1]",
            [](const std::string& d) { return ConfigValue::of_float(distract::parse_difficulty(d)).to_yaml(); });
  flags.add(sub, "--distraction-frames", "distraction.frames", "video stream bank size");
  flags.add(sub, "--dcs-videos", "distraction.dcs_videos", "distracting_cs: use the first N clips (0 = from the difficulty)");
  flags.add(sub, "--dcs-sky-size", "distraction.sky_size", "distracting_cs sky texture side in pixels");
  flags.add(sub, "--distraction-cache-mb", "distraction.cache_mb", "Decoded-clip cache bound per source (MiB)");
}

}  // namespace hrssm::cli
