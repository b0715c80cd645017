#include "train/saliency.h"

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <memory>
#include <numeric>

#include "common/error.h"
#include "io/image.h"
#include "io/video_writer.h"
#include "nn/generator.h"
#include "nn/grad_cam.h"
#include "train/pool_views.h"

namespace hrssm::train {
namespace {

namespace fs = std::filesystem;

void check_options(const SaliencyOptions& o, const env::EnvPool& envs) {
  if (o.episodes < 1) throw UsageError("saliency: needs at least 1 episode");
  if (o.scale < 1) throw UsageError("saliency: scale must be >= 1");
  if (!(o.alpha >= 0.0 && o.alpha <= 1.0)) throw UsageError("saliency: alpha must lie in [0, 1]");
  if (o.out_dir.empty()) throw UsageError("saliency: no output folder given");
  if (envs.size() != 1) throw UsageError("saliency: needs a pool of exactly one env");
}

// Where the frames go: numbered PNGs and one video, and the running totals of the result.
class FrameSink {
 public:
  FrameSink(const SaliencyOptions& o, int width, int height, SaliencyResult& result)
      : dir_(o.out_dir), result_(result) {
    result_.width = width;
    result_.height = height;
    result_.video = (dir_ / "saliency.mp4").string();
    video_ = std::make_unique<io::VideoWriter>(result_.video, width, height, o.fps);
  }

  // overlay: uint8 (height, width, 3) on any device; frame: the map and target it shows.
  void add(const torch::Tensor& overlay, const SaliencyFrame& frame) {
    io::Image img(result_.width, result_.height, 3);
    const torch::Tensor host = overlay.to(torch::kCPU).contiguous();
    std::memcpy(img.data.data(), host.data_ptr<uint8_t>(), img.data.size());
    char name[32];
    std::snprintf(name, sizeof name, "frame_%04d.png", result_.frames);
    result_.pngs.push_back((dir_ / name).string());
    io::write_png(result_.pngs.back(), img);
    video_->write(img.data.data());
    ++result_.frames;
    target_sum_ += frame.target.sum().item<double>();
    result_.zero_maps += frame.map.max().item<double>() == 0.0;
  }

  void close() {
    video_->close();
    result_.target_mean = result_.frames > 0 ? target_sum_ / result_.frames : 0.0;
  }

 private:
  fs::path dir_;
  SaliencyResult& result_;
  std::unique_ptr<io::VideoWriter> video_;
  double target_sum_ = 0.0;
};

// One episode on env 0, as evaluate() plays it (fresh agent state, actor mode), with a map for
// every observation: the reset frame, each step's frame and the last one (which gets no action).
void play_episode(agent::Agent& agent, env::EnvPool& envs, const SaliencyOptions& o, FrameSink& sink,
                  SaliencyResult& result) {
  envs.reset(0);
  agent::PolicyState state;
  double ret = 0.0;
  int64_t steps = 0;
  for (;;) {
    const torch::Tensor image = image_view(envs);
    const SaliencyFrame frame = saliency_frame(agent, image, first_view(envs), state, o.target);
    sink.add(heat_overlay(image[0].to(agent.device()), frame.map[0], o.scale, o.alpha), frame);
    if (envs.is_last()[0]) break;
    torch::Tensor action;
    {
      torch::NoGradGuard no_grad;  // acting needs no graph
      action = agent.act(frame.post, state, /*training=*/false);
    }
    const torch::Tensor host = action.to(torch::kCPU, torch::kFloat32).contiguous();
    envs.step(host.data_ptr<float>());
    ret += envs.rewards()[0];
    ++steps;
  }
  result.returns.push_back(ret);
  result.lengths.push_back(steps);
}

}  // namespace

torch::Tensor saliency_snapshot(agent::Agent& agent, const EpisodeFrames& episode, SaliencyTarget target,
                                int64_t max_maps, int64_t scale, double alpha) {
  // T: the frames that an action followed (o_T, the last, follows the last action).
  const int64_t steps = std::min(static_cast<int64_t>(episode.frames().size()) - 1,
                                 static_cast<int64_t>(episode.actions().size()));
  const int64_t h = episode.height(), w = episode.width();
  if (steps < 1 || max_maps < 1) return torch::empty({0, h * scale, w * scale, 3}, torch::kUInt8);
  const nn::GeneratorRestore restore(agent.device());
  const int64_t stride = (steps + max_maps - 1) / max_maps;
  const int64_t a_dim = agent.action_dim();
  agent::PolicyState state;
  std::vector<torch::Tensor> overlays;
  for (int64_t t = 0; t < steps; ++t) {
    const torch::Tensor image =
        torch::from_blob(const_cast<uint8_t*>(episode.frames()[t].data()), {1, h, w, 3}, torch::kUInt8).to(agent.device());
    const torch::Tensor first = torch::full({1}, t == 0, torch::kBool);
    world::State post;
    if (t % stride == 0) {
      const SaliencyFrame frame = saliency_frame(agent, image, first, state, target);
      overlays.push_back(heat_overlay(image[0], frame.map[0], scale, alpha).to(torch::kCPU));
      post = frame.post;
    } else {
      torch::NoGradGuard no_grad;  // not InferenceMode: a later map's graph reads this posterior
      post = agent.observe(agent.world_model().embed(image), first, state);
    }
    // The next frame's history: this posterior and the action taken after it, as act() leaves them.
    state.latent = post;
    state.action = torch::from_blob(const_cast<float*>(episode.actions()[t].data()), {1, a_dim}, torch::kFloat32)
                       .to(agent.device())
                       .clone();
  }
  return torch::stack(overlays);
}

SaliencyTarget parse_saliency_target(const std::string& name) {
  if (name == "reward") return SaliencyTarget::kReward;
  if (name == "value") return SaliencyTarget::kValue;
  throw UsageError("saliency: target must be reward or value, not '" + name + "'");
}

std::string saliency_target_name(SaliencyTarget target) {
  return target == SaliencyTarget::kValue ? "value" : "reward";
}

torch::Tensor saliency_target_value(agent::Agent& agent, const torch::Tensor& feat, SaliencyTarget target) {
  // Both heads are twohot symlog distributions; mean() is their prediction (symexp of the
  // expected bin), the number the agent acts on.
  if (target == SaliencyTarget::kValue) return agent.behavior()->critic->dist(feat).mean();
  return agent.world_model().predict_reward(feat);  // reads head_input(feat) as training does
}

SaliencyFrame saliency_frame(agent::Agent& agent, const torch::Tensor& image, const torch::Tensor& is_first,
                             agent::PolicyState& state, SaliencyTarget target) {
  torch::AutoGradMode enable_grad(true);
  torch::Tensor a;
  {
    // The graph starts at A: the convs below it need none, Grad-CAM only asks for dy/dA.
    torch::NoGradGuard no_grad;
    a = agent.world_model().embed_feature_map(image);
  }
  a.requires_grad_(true);
  // embed_feature_map(image).flatten(1) is exactly what policy() feeds the posterior.
  const world::State post = agent.observe(a.flatten(1), is_first, state);
  const torch::Tensor y = saliency_target_value(agent, world::feat(post), target);
  SaliencyFrame f;
  f.map = nn::upsample_and_normalise(nn::grad_cam_of(a, y), image.size(1), image.size(2));
  f.target = y.detach();
  f.post = post.detach();
  return f;
}

torch::Tensor jet_colormap(const torch::Tensor& v) {
  // Each channel is a tent of half-width 1.5 over 4v, centred at 3 (red), 2 (green), 1 (blue).
  const torch::Tensor x = 4.0 * v.clamp(0.0, 1.0);
  auto tent = [&](double centre) { return (1.5 - (x - centre).abs()).clamp(0.0, 1.0); };
  return torch::stack({tent(3.0), tent(2.0), tent(1.0)}, -1);
}

torch::Tensor heat_overlay(const torch::Tensor& image, const torch::Tensor& map, int64_t scale, double alpha) {
  const torch::Tensor rgb = image.to(torch::kFloat32) / 255.0;
  const torch::Tensor blend = (1.0 - alpha) * rgb + alpha * jet_colormap(map.to(torch::kFloat32));
  const torch::Tensor bytes = (blend * 255.0).round().clamp(0.0, 255.0).to(torch::kUInt8);
  return bytes.repeat_interleave(scale, 0).repeat_interleave(scale, 1);
}

nlohmann::json SaliencyResult::to_json() const {
  const double total = std::accumulate(returns.begin(), returns.end(), 0.0);
  nlohmann::json j;
  j["frames_written"] = frames;
  j["episodes"] = returns.size();
  j["returns"] = returns;
  j["return"] = returns.empty() ? 0.0 : total / static_cast<double>(returns.size());
  j["lengths"] = lengths;
  j["width"] = width;
  j["height"] = height;
  j["video"] = video;
  j["first_frame"] = pngs.empty() ? "" : pngs.front();
  j["last_frame"] = pngs.empty() ? "" : pngs.back();
  j["target_mean"] = target_mean;
  j["zero_maps"] = zero_maps;
  return j;
}

SaliencyResult render_saliency(agent::Agent& agent, env::EnvPool& envs, const SaliencyOptions& options) {
  check_options(options, envs);
  fs::create_directories(options.out_dir);
  const auto& cfg = envs.env(0).config();
  SaliencyResult result;
  FrameSink sink(options, cfg.width * static_cast<int>(options.scale), cfg.height * static_cast<int>(options.scale),
                 result);
  for (int e = 0; e < options.episodes; ++e) {
    play_episode(agent, envs, options, sink, result);
    if (options.progress)
      std::fprintf(stderr, "saliency: episode %d/%d: %lld steps, return %.2f, %d frames written\n", e + 1,
                   options.episodes, static_cast<long long>(result.lengths.back()), result.returns.back(),
                   result.frames);
  }
  sink.close();
  return result;
}

}  // namespace hrssm::train
