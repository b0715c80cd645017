#include "train/evaluate.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <memory>

#include "common/error.h"
#include "io/video_writer.h"
#include "train/pool_views.h"

namespace hrssm::train {
namespace {

// One round: every env plays one episode; returns per env, in env order.
struct Round {
  std::vector<double> returns;
  std::vector<int64_t> lengths;
  std::vector<int> success, success_once;  // per env; -1 when the task has no success metric
};

Round play_round(agent::Agent& agent, env::EnvPool& envs, bool sample,
                 std::vector<std::unique_ptr<io::VideoWriter>>& writers,
                 const std::function<void(const uint8_t*)>& env0_frame,
                 const std::function<void(const float*)>& env0_action) {
  const int n = envs.size();
  const int frame_bytes = envs.image_bytes();
  Round round{std::vector<double>(n, 0.0), std::vector<int64_t>(n, 0), std::vector<int>(n, -1),
              std::vector<int>(n, -1)};
  std::vector<bool> done(n, false);
  int remaining = n;
  envs.reset_all();
  agent::PolicyState state;
  auto write_frames = [&] {
    for (int i = 0; i < n; ++i)
      if (!done[i] && writers[i]) writers[i]->write(envs.images().data() + static_cast<size_t>(i) * frame_bytes);
    if (!done[0] && env0_frame) env0_frame(envs.images().data());
  };
  write_frames();
  while (remaining > 0) {
    const torch::Tensor action = agent.policy(image_view(envs), first_view(envs), state, sample)
                                     .to(torch::kCPU, torch::kFloat32)
                                     .contiguous();
    if (!done[0] && env0_action) env0_action(action.data_ptr<float>());
    envs.step(action.data_ptr<float>());
    for (int i = 0; i < n; ++i) {
      if (done[i]) continue;
      round.returns[i] += envs.rewards()[i];
      round.lengths[i] += 1;
      const int success = envs.success()[i];
      round.success[i] = success;
      round.success_once[i] = std::max(round.success_once[i], success);
      if (envs.is_last()[i]) {
        done[i] = true;
        --remaining;
        if (writers[i]) writers[i]->write(envs.images().data() + static_cast<size_t>(i) * frame_bytes);
        if (i == 0 && env0_frame) env0_frame(envs.images().data());
      }
    }
    write_frames();
  }
  return round;
}

}  // namespace

double EvalResult::mean() const {
  if (returns.empty()) return 0.0;
  double s = 0.0;
  for (double r : returns) s += r;
  return s / static_cast<double>(returns.size());
}

double EvalResult::stddev() const {
  if (returns.empty()) return 0.0;
  const double m = mean();
  double s = 0.0;
  for (double r : returns) s += (r - m) * (r - m);
  return std::sqrt(s / static_cast<double>(returns.size()));
}

namespace {

double rate(const std::vector<int>& flags) {
  if (flags.empty()) return std::nan("");
  double s = 0.0;
  for (int f : flags) s += f;
  return s / static_cast<double>(flags.size());
}

}  // namespace

double EvalResult::success_rate() const { return rate(success); }
double EvalResult::success_once_rate() const { return rate(success_once); }

nlohmann::json EvalResult::to_json() const {
  nlohmann::json j;
  j["episodes"] = returns.size();
  j["mean"] = mean();
  j["std"] = stddev();
  j["returns"] = returns;
  j["lengths"] = lengths;
  if (!success.empty()) {
    j["success_rate"] = success_rate();
    j["success_once_rate"] = success_once_rate();
    j["success"] = success;
  }
  if (!videos.empty()) j["videos"] = videos;
  return j;
}

EvalResult evaluate(agent::Agent& agent, env::EnvPool& envs, const EvalOptions& options) {
  if (options.episodes < 1) throw UsageError("evaluation needs at least 1 episode");
  EvalResult result;
  const auto& cfg = envs.env(0).config();
  if (!options.video_dir.empty()) std::filesystem::create_directories(options.video_dir);
  while (static_cast<int>(result.returns.size()) < options.episodes) {
    const int start = static_cast<int>(result.returns.size());
    const int wanted = std::min(envs.size(), options.episodes - start);
    std::vector<std::unique_ptr<io::VideoWriter>> writers(envs.size());
    std::vector<std::string> paths(envs.size());
    if (!options.video_dir.empty()) {
      for (int i = 0; i < wanted; ++i) {
        paths[i] = (std::filesystem::path(options.video_dir) /
                    (options.video_prefix + "episode_" + std::to_string(start + i) + ".mp4"))
                       .string();
        writers[i] = std::make_unique<io::VideoWriter>(paths[i], cfg.width, cfg.height, options.video_fps);
      }
    }
    const Round round = play_round(agent, envs, options.training_policy, writers,
                                   start == 0 ? options.first_episode_frame : nullptr,
                                   start == 0 ? options.first_episode_action : nullptr);
    for (int i = 0; i < wanted; ++i) {
      result.returns.push_back(round.returns[i]);
      result.lengths.push_back(round.lengths[i]);
      if (round.success[i] >= 0) {
        result.success.push_back(round.success[i]);
        result.success_once.push_back(round.success_once[i]);
      }
      if (writers[i]) {
        writers[i]->close();
        result.videos.push_back(paths[i]);
      }
    }
  }
  return result;
}

}  // namespace hrssm::train
