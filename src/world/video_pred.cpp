#include "world/video_pred.h"

#include "common/error.h"
#include "nn/autocast.h"
#include "world/cube_mask.h"
#include "world/world_model.h"

namespace hrssm::world {
namespace {

// Preprocessed images (B, T, H, W, 3) in [-0.5, 0.5] -> uint8 (T, H, B*W, 3), sequences side by side.
torch::Tensor side_by_side(const torch::Tensor& image) {
  const torch::Tensor x = image.permute({1, 2, 0, 3, 4});  // (T, H, B, W, 3)
  const torch::Tensor u8 = ((x + 0.5).clamp(0.0, 1.0) * 255.0).round().to(torch::kUInt8);
  return u8.reshape({x.size(0), x.size(1), x.size(2) * x.size(3), x.size(4)}).contiguous();
}

Batch first_rows(const Batch& b, int64_t rows) {
  const int64_t n = std::min(rows, b.image.size(0));
  return Batch{b.image.narrow(0, 0, n), b.action.narrow(0, 0, n), b.reward.narrow(0, 0, n),
               b.is_first.narrow(0, 0, n), b.is_terminal.narrow(0, 0, n)};
}

}  // namespace

torch::Tensor open_loop_video(WorldModel& model, const Batch& batch, int64_t rows, int64_t context) {
  if (!model.decoder) throw UsageError("open_loop_video: the model has no decoder");
  if (rows < 1 || context < 1) throw UsageError("open_loop_video: rows and context must be >= 1");
  torch::NoGradGuard no_grad;
  nn::Autocast autocast(model.precision());
  const ModelInput in = preprocess(first_rows(batch, rows), model.device());
  const int64_t steps = in.image.size(1);
  const int64_t seen = std::min(context, steps);
  const torch::Tensor embed = model.encoder(in.image.narrow(1, 0, seen));
  const State post =
      model.rssm->observe(embed, in.action.narrow(1, 0, seen), in.is_first.narrow(1, 0, seen), /*sample=*/false).first;
  std::vector<State> per_step;
  for (int64_t t = 0; t < seen; ++t) per_step.push_back(post.select(1, t));
  State state = per_step.back();
  for (int64_t t = seen; t < steps; ++t) {
    state = model.rssm->img_step(state, in.action.select(1, t), /*sample=*/false);
    per_step.push_back(state);
  }
  const torch::Tensor predicted = model.decoder(feat(State::stack(per_step, 1))).to(torch::kFloat32);  // (B, T, H, W, 3)
  const torch::Tensor truth = in.image;
  const torch::Tensor error = (predicted.clamp(-0.5, 0.5) - truth) / 2.0;  // (model - truth + 1) / 2, shifted like the images
  return torch::cat({side_by_side(truth), side_by_side(predicted), side_by_side(error)}, 1).to(torch::kCPU);
}

torch::Tensor masked_input_video(WorldModel& model, const Batch& batch, int64_t rows) {
  if (!model.mask_generator()) throw UsageError("masked_input_video: the model does not mask its input");
  if (rows < 1) throw UsageError("masked_input_video: rows must be >= 1");
  torch::NoGradGuard no_grad;
  const ModelInput in = preprocess(first_rows(batch, rows), model.device());
  CubeMaskGenerator copy = *model.mask_generator();
  const torch::Tensor mask = copy.sample(in.image.size(0), in.image.size(1), model.device());
  const torch::Tensor masked = apply_cube_mask(in.image, mask);
  return torch::cat({side_by_side(in.image), side_by_side(masked)}, 1).to(torch::kCPU);
}

}  // namespace hrssm::world
