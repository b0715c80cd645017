// make_distraction(): DistractionSpec + task -> the hook (or chain of hooks) of that mode.
#include <optional>
#include <set>
#include <string>

#include "common/error.h"
#include "common/rng.h"
#include "distract/dcs_background.h"
#include "distract/dcs_camera.h"
#include "distract/dcs_color.h"
#include "distract/dmcgb_color.h"
#include "distract/green_screen.h"
#include "distract/hook_chain.h"
#include "distract/media_source.h"
#include "distract/natural_video.h"
#include "distract/spec.h"
#include "distract/still_images.h"
#include "env/task.h"

namespace hrssm::distract {

namespace {

constexpr int kDcsMaxClipFrames = 128;
// Clips played per episode need at most 501 frames from any start; 1000 bounds the memory of
// long videos (12 MB per clip at 64x64 colour).
constexpr int kMaxClipFrames = 1000;

// The domains of the registered tasks that have DCS traits, comma separated.
std::string dcs_domain_list() {
  std::set<std::string> domains;
  for (const std::string& name : env::task_names()) {
    const auto task = env::make_task(name);
    if (task->traits().dcs) domains.insert(task->domain());
  }
  std::string list;
  for (const std::string& d : domains) list += (list.empty() ? "" : ", ") + d;
  return list;
}

// The task's DCS traits; UsageError naming the mode and the task when DCS does not support it.
env::DcsTraits require_dcs_traits(const std::string& mode, const env::Task& task) {
  const std::optional<env::DcsTraits> traits = task.traits().dcs;
  if (!traits)
    throw UsageError(mode + " does not support task '" + task.name() + "' (domain " + task.domain() +
                     "); allowed domains: " + dcs_domain_list());
  return *traits;
}

Playback playback_of(const DistractionSpec& s) {
  const std::string p = effective_playback(s);
  return p == "stream" ? Playback::Stream : p == "sequence" ? Playback::Sequence : Playback::Episode;
}

std::shared_ptr<ClipCache> cache_for(const DistractionSpec& s, ClipLayout layout, FrameFormat fmt) {
  return ClipCache::shared(open_source(s.source, layout), fmt, s.cache_mb << 20);
}

std::unique_ptr<env::VisualHook> make_video(const DistractionSpec& s, const env::Task& task, uint64_t seed) {
  const Playback pb = playback_of(s);
  FrameFormat fmt{s.width, s.height, !s.color, pb == Playback::Stream ? s.total_frames : kMaxClipFrames};
  BackgroundKey key(parse_key_rule(effective_key(s)), true);
  return std::make_unique<NaturalVideoHook>(key, cache_for(s, ClipLayout::Clips, fmt), pb, s.total_frames,
                                            task.traits().white_floor_domain, seed);
}

std::unique_ptr<env::VisualHook> make_green_screen(const DistractionSpec& s, bool hard, uint64_t seed) {
  FrameFormat fmt{s.width, s.height, false, kMaxClipFrames, true};  // torch bilinear + truncation (5b)
  BackgroundKey key(parse_key_rule(effective_key(s)), hard);
  return std::make_unique<GreenScreenHook>(key, cache_for(s, ClipLayout::Clips, fmt), hard, playback_of(s), seed);
}

std::unique_ptr<env::VisualHook> make_images(const DistractionSpec& s, uint64_t seed) {
  FrameFormat fmt{s.width, s.height, false, 1};
  BackgroundKey key(parse_key_rule(effective_key(s)), true);
  return std::make_unique<StillImagesHook>(key, cache_for(s, ClipLayout::Stills, fmt), seed);
}

std::unique_ptr<env::VisualHook> make_camera(const DistractionSpec& s, const env::DcsTraits& traits, uint64_t seed) {
  return std::make_unique<DcsCameraHook>(s.difficulty, traits.camera_upper_quadrant, seed);
}

// Background, camera, colour: the wrapper order of the DCS port.
std::unique_ptr<env::VisualHook> make_dcs(const DistractionSpec& s, const env::DcsTraits& traits, uint64_t seed) {
  // DAVIS clips have about 50-100 frames; the cap bounds memory for long videos (and the
  // procedural clips) at large sky sizes.
  FrameFormat fmt{s.sky_size, s.sky_size, false, kDcsMaxClipFrames};
  const int videos = s.dcs_videos > 0 ? s.dcs_videos : dcs_video_count(s.difficulty);
  auto chain = std::make_unique<HookChain>();
  chain->add(std::make_unique<DcsBackgroundHook>(cache_for(s, ClipLayout::Clips, fmt), videos,
                                                 traits.floor_alpha, HookChain::seed_for(seed, 0)));
  chain->add(make_camera(s, traits, HookChain::seed_for(seed, 1)));
  chain->add(std::make_unique<DcsColorHook>(s.difficulty, HookChain::seed_for(seed, 2)));
  return chain;
}

}  // namespace

std::unique_ptr<env::VisualHook> make_distraction(const DistractionSpec& spec, const env::Task& task,
                                                  uint64_t seed) {
  validate(spec);
  const std::string mode = parse_mode(spec.mode);
  const uint64_t s = Rng(seed).fork("distraction").next_u64();
  if (mode == "none") return nullptr;
  if (mode == "video") return make_video(spec, task, s);
  if (mode == "color_easy" || mode == "color_hard") return std::make_unique<DmcgbColorHook>(mode == "color_hard", s);
  if (mode == "video_easy" || mode == "video_hard") return make_green_screen(spec, mode == "video_hard", s);
  if (mode == "images") return make_images(spec, s);
  const env::DcsTraits traits = require_dcs_traits(mode, task);
  if (mode == "camera") return make_camera(spec, traits, s);
  return make_dcs(spec, traits, s);
}

}  // namespace hrssm::distract
