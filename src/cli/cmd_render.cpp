// `hrssm render`: step a task with a random policy and write the frames as PNGs and an mp4.
#include <cstdio>
#include <filesystem>

#include <fmt/format.h>

#include "cli/command.h"
#include "cli/config_flags.h"
#include "cli/env_options.h"
#include "common/error.h"
#include "common/rng.h"
#include "distract/spec.h"
#include "io/image.h"
#include "io/video_writer.h"

namespace hrssm::cli {
namespace {

struct RenderCommandOptions {
  EnvOptions env;
  ConfigFlags distraction;
  int frames = 100;
  std::string out;
  double fps = 25.0;
  bool no_png = false;
};

int run(const RenderCommandOptions& o) {
  check_env_options(o.env);
  if (o.env.size % 2 != 0) throw UsageError("--size must be even (the mp4 uses yuv420p)");
  Config config = Config::load();
  config.set_value("env.size", ConfigValue::parse("[" + std::to_string(o.env.size) + ", " + std::to_string(o.env.size) + "]"));
  config.set_value("task", ConfigValue::of_string(o.env.task));  // the task's default distraction
  o.distraction.apply(config);
  const distract::DistractionSpec spec = distract::distractions_from_config(config).train;
  auto e = make_env(o.env, o.env.seed, /*render=*/true);
  e->set_hook(distract::make_distraction(spec, e->task(), Rng(o.env.seed).fork("distraction").next_u64()));
  e->reset();  // the first frame: GL starts here, so a missing renderer fails before anything is written
  // Created only once every option has been checked: bad input writes nothing.
  std::error_code ec;
  std::filesystem::create_directories(o.out, ec);
  if (ec) throw UsageError("cannot create output directory '" + o.out + "': " + ec.message());
  Rng policy_rng = Rng(o.env.seed).fork("policy");
  std::vector<float> action(e->action_dim());
  const std::string video_path = (std::filesystem::path(o.out) / "episode.mp4").string();
  io::VideoWriter video(video_path, o.env.size, o.env.size, o.fps);
  io::Image frame(o.env.size, o.env.size, 3);
  for (int t = 0; t < o.frames; ++t) {
    if (t > 0) {
      for (auto& a : action) a = static_cast<float>(policy_rng.uniform(-1, 1));
      e->step(action);
    }
    frame.data = e->last().image;
    if (!o.no_png) io::write_png((std::filesystem::path(o.out) / fmt::format("frame_{:04d}.png", t)).string(), frame);
    video.write(frame.data.data());
  }
  video.close();
  const EpisodeSettings episode = episode_settings(o.env);
  std::printf("wrote %d frames of %s (%dx%d, action repeat %d from %s, distraction %s) to %s (%s)\n", o.frames,
              env::canonical_task_name(o.env.task).c_str(), o.env.size, o.env.size, episode.action_repeat,
              episode.action_repeat_from.c_str(), distract::describe(spec).c_str(), video_path.c_str(),
              video.codec_name().c_str());
  return 0;
}

CommandRegistration reg("render", "Render a task under a random policy to DIR/frame_NNNN.png and DIR/episode.mp4",
                        [](CLI::App& sub) {
                          auto o = std::make_shared<RenderCommandOptions>();
                          add_env_options(sub, o->env);
                          add_distraction_flags(sub, o->distraction, /*eval_flags=*/false);
                          sub.add_option("--frames", o->frames, "Frames to write (the reset frame counts)")
                              ->check(CLI::Range(1, 1000000))
                              ->capture_default_str();
                          sub.add_option("--fps", o->fps, "Frame rate of the mp4")->check(CLI::PositiveNumber)->capture_default_str();
                          sub.add_flag("--no-png", o->no_png, "Write only the mp4");
                          sub.add_option("--out", o->out, "Output directory (created if missing)")->required();
                          return [o] { return run(*o); };
                        });

}  // namespace
}  // namespace hrssm::cli
