#include "world/cube_mask.h"

#include <vector>

#include <string>

#include "common/error.h"

namespace hrssm::world {

void visit(fields::Visitor& v, CubeMaskOptions& o) {
  v.block("hrssm");
  HRSSM_FIELD(v, o, mask_ratio);
  HRSSM_FIELD(v, o, patch_size);
  HRSSM_FIELD(v, o, block_size);
  HRSSM_FIELD(v, o, mask_per_sequence);
}

CubeMaskOptions::CubeMaskOptions() { fields::load_defaults(*this); }

int64_t CubeMaskOptions::grid() const { return image_size / patch_size; }

int64_t CubeMaskOptions::masked_count() const {
  // int() truncation as in the reference: int(0.5 * 36) = 18.
  return static_cast<int64_t>(mask_ratio * static_cast<double>(grid() * grid()));
}

void CubeMaskOptions::validate() const {
  if (image_size <= 0) throw UsageError("cube mask: image size must be positive, got " + std::to_string(image_size));
  if (patch_size <= 0 || patch_size > image_size)
    throw UsageError("cube mask: patch_size must be in [1, image size " + std::to_string(image_size) +
                     "], got " + std::to_string(patch_size));
  if (!(mask_ratio >= 0.0 && mask_ratio <= 1.0))
    throw UsageError("cube mask: mask_ratio must be in [0, 1], got " + std::to_string(mask_ratio));
  if (block_size <= 0) throw UsageError("cube mask: block_size must be positive, got " + std::to_string(block_size));
}

CubeMaskGenerator::CubeMaskGenerator(const CubeMaskOptions& options, Rng rng)
    : options_(options), rng_(rng) {
  options_.validate();
  const int64_t cells = options_.grid() * options_.grid();
  // Unmasked patches first, then the masked ones, as the reference's base vector.
  base_.assign(static_cast<size_t>(cells), 0.0f);
  for (int64_t i = cells - options_.masked_count(); i < cells; ++i) base_[static_cast<size_t>(i)] = 1.0f;
}

torch::Tensor CubeMaskGenerator::patterns(int64_t count) {
  const int64_t g = options_.grid();
  const size_t cells = base_.size();
  torch::Tensor out = torch::empty({count, g, g}, torch::kFloat32);
  float* dst = out.data_ptr<float>();
  std::vector<float> order(cells);
  for (int64_t c = 0; c < count; ++c) {
    // Fisher-Yates from the sorted base every time. The reference permutes one vector in place
    // from block to block; a uniform shuffle of any arrangement is uniform and independent of it,
    // so the masks have the same distribution, and the Rng state alone is the generator's whole
    // state (checkpoints restore the exact mask stream from it).
    order = base_;
    for (size_t i = cells - 1; i > 0; --i) {
      const size_t j = static_cast<size_t>(rng_.randint(i + 1));
      std::swap(order[i], order[j]);
    }
    std::copy(order.begin(), order.end(), dst + c * static_cast<int64_t>(cells));
  }
  return out;
}

torch::Tensor upsample_patches(const torch::Tensor& patterns, int64_t size) {
  const int64_t g = patterns.size(-1);
  // Integer form of floor(dst * g / size): exact, unlike a float scale.
  const torch::Tensor source =
      torch::div(torch::arange(size, torch::dtype(torch::kLong).device(patterns.device())) * g, size,
                 "floor");
  return patterns.index_select(-2, source).index_select(-1, source);
}

torch::Tensor CubeMaskGenerator::sample(int64_t batch, int64_t length, const torch::Device& device) {
  if (length <= 0) throw UsageError("cube mask: sequence length must be positive, got " + std::to_string(length));
  const int64_t blocks = (length + options_.block_size - 1) / options_.block_size;
  const int64_t cubes = options_.mask_per_sequence ? batch : 1;
  // The patterns come from the generator's host Rng (its state is what checkpoints restore). To
  // a GPU they go from pinned memory without a host sync: the copy is queued with the step's work.
  torch::Tensor host = patterns(cubes * blocks);
  if (device.is_cuda()) host = host.pin_memory();
  torch::Tensor flags = host.to(device, /*non_blocking=*/device.is_cuda())
                            .view({cubes, blocks, options_.grid(), options_.grid()});
  torch::Tensor frames = upsample_patches(flags, options_.image_size);  // (cubes, blocks, H, W)
  return frames.repeat_interleave(options_.block_size, 1).narrow(1, 0, length);
}

torch::Tensor apply_cube_mask(const torch::Tensor& image, const torch::Tensor& mask) {
  return image * (1.0 - mask).unsqueeze(-1);
}

}  // namespace hrssm::world
