#include "distract/spec.h"

#include <algorithm>
#include <cstdlib>

#include <fmt/format.h>

#include "common/error.h"
#include "env/task.h"

namespace hrssm::distract {

const std::vector<std::string>& distraction_modes() {
  static const std::vector<std::string> modes{"none",       "video",      "color_easy", "color_hard", "video_easy",
                                              "video_hard", "camera",     "distracting_cs", "images"};
  return modes;
}

static std::string joined_modes() {
  std::string s;
  for (const auto& m : distraction_modes()) s += (s.empty() ? "" : ", ") + m;
  return s;
}

std::string parse_mode(const std::string& mode) {
  if (mode == "sensor_cs") return "camera";
  const auto& modes = distraction_modes();
  if (std::find(modes.begin(), modes.end(), mode) != modes.end()) return mode;
  throw UsageError("unknown distraction mode '" + mode + "'; expected one of " + joined_modes());
}

double parse_difficulty(const std::string& text) {
  if (text == "easy") return 0.1;
  if (text == "medium") return 0.2;
  if (text == "hard") return 0.3;
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (text.empty() || end != text.c_str() + text.size() || !(v > 0.0 && v <= 1.0))
    throw UsageError("bad difficulty '" + text + "'; expected easy, medium, hard or a number in (0, 1]");
  return v;
}

std::string effective_key(const DistractionSpec& s) {
  if (!s.key.empty()) return s.key;
  return s.mode == "video_easy" || s.mode == "video_hard" ? "green" : "segmentation";
}

std::string effective_playback(const DistractionSpec& s) {
  if (!s.playback.empty()) return s.playback;
  if (s.mode == "video") return "stream";
  if (s.mode == "video_easy" || s.mode == "video_hard") return "sequence";
  return "episode";
}

int dcs_video_count(double s) {
  constexpr double eps = 1e-9;
  if (s >= 0.3 - eps) return 0;
  if (s >= 0.2 - eps) return 8;
  if (s >= 0.15 - eps) return 6;
  if (s >= 0.1 - eps) return 4;
  return 2;
}

void validate(const DistractionSpec& s) {
  parse_mode(s.mode);
  const std::string key = effective_key(s);
  if (key != "segmentation" && key != "blue" && key != "green")
    throw UsageError("unknown distraction key '" + key + "'; expected segmentation, blue or green");
  const std::string pb = effective_playback(s);
  if (pb != "stream" && pb != "episode" && pb != "sequence")
    throw UsageError("unknown distraction playback '" + pb + "'; expected stream, episode or sequence");
  if (pb == "stream" && s.mode != "video")
    throw UsageError("distraction playback 'stream' exists only for mode video (mode is " + s.mode + ")");
  if (pb == "sequence" && s.mode != "video_easy" && s.mode != "video_hard")
    throw UsageError("distraction playback 'sequence' exists only for video_easy/video_hard (mode is " + s.mode +
                     ")");
  if (!(s.difficulty > 0.0 && s.difficulty <= 1.0))
    throw UsageError(fmt::format("bad difficulty {}; expected a number in (0, 1]", s.difficulty));
  if (s.width <= 0 || s.height <= 0)
    throw UsageError(fmt::format("bad distraction frame size {}x{}", s.width, s.height));
  if (s.total_frames <= 0) throw UsageError(fmt::format("bad distraction frame count {}", s.total_frames));
  if (s.dcs_videos < 0) throw UsageError(fmt::format("bad DCS video count {}", s.dcs_videos));
  if (s.sky_size < 8) throw UsageError(fmt::format("bad DCS sky size {}", s.sky_size));
  if (s.cache_mb == 0) throw UsageError("the distraction cache size must be positive");
}

DistractionSpec eval_spec(const DistractionSpec& train, const std::string& eval_mode,
                          const std::string& eval_source) {
  DistractionSpec e = train;
  if (!eval_mode.empty()) e.mode = parse_mode(eval_mode);
  // A playback the evaluation mode does not have falls back to that mode's default.
  const bool dmcgb_video = e.mode == "video_easy" || e.mode == "video_hard";
  if ((e.playback == "stream" && e.mode != "video") || (e.playback == "sequence" && !dmcgb_video))
    e.playback.clear();
  if (!eval_source.empty()) e.source = eval_source;
  return e;
}

// Mode "none" with a source other than the built-in one: the task's default distraction
// (TaskTraits::default_distraction; `images` for lift_cube / turn_faucet, none for DMC).
static std::string task_default_mode(const DistractionSpec& s, const std::string& task) {
  if (s.mode != "none" || s.source == config_default<std::string>("distraction.source")) return s.mode;
  return parse_mode(env::make_task(task)->traits().default_distraction);
}

RunDistractions distractions_from_config(const Config& config) {
  const ConfigBlock block(config, "distraction");
  DistractionSpec s;
  s.mode = parse_mode(block.get<std::string>("mode"));
  s.source = block.get<std::string>("source");
  s.color = block.get<bool>("color");
  s.key = block.get<std::string>("key");
  s.playback = block.get<std::string>("playback");
  s.difficulty = block.get<double>("difficulty");
  s.total_frames = block.get<int>("frames");
  s.dcs_videos = block.get<int>("dcs_videos");
  s.sky_size = block.get<int>("sky_size");
  const int64_t cache_mb = block.get<int64_t>("cache_mb");
  if (cache_mb < 1) throw UsageError("config distraction.cache_mb must be >= 1, got " + std::to_string(cache_mb));
  s.cache_mb = static_cast<size_t>(cache_mb);
  const auto size = config.get<std::vector<int>>("env.size");
  if (size.size() != 2) throw UsageError("config env.size must be [height, width]");
  s.height = size[0];
  s.width = size[1];
  s.mode = task_default_mode(s, config.get<std::string>("task"));
  const std::string eval_mode = block.get<std::string>("eval_mode");
  const std::string eval_source = block.get<std::string>("eval_source");
  block.expect_all_read();
  validate(s);
  RunDistractions out{s, eval_spec(s, eval_mode, eval_source)};
  validate(out.eval);
  return out;
}

std::string describe(const DistractionSpec& s) {
  const std::string mode = parse_mode(s.mode);
  if (mode == "none") return "none";
  if (mode == "color_easy" || mode == "color_hard") return mode;
  if (mode == "camera") return fmt::format("camera(difficulty={})", s.difficulty);
  if (mode == "distracting_cs")
    return fmt::format("distracting_cs(source={}, difficulty={}, videos={}, sky={})", s.source, s.difficulty,
                       s.dcs_videos ? s.dcs_videos : dcs_video_count(s.difficulty), s.sky_size);
  return fmt::format("{}(source={}, key={}, playback={}{})", mode, s.source, effective_key(s),
                     effective_playback(s), mode == "video" ? (s.color ? ", colour" : ", grey") : "");
}

}  // namespace hrssm::distract
