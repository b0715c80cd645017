// Cube (tube) masking of HRSSM (docs/spec.md §4).
//
// The image is split into a g x g patch grid, g = image_size / patch_size (6 at 64 px / 10), and
// the grid is nearest-upsampled to the image (PyTorch legacy "nearest": source = floor(dst*g/H)),
// so patches are 10 or 11 px wide at 64 px. Each temporal block of `block_size` consecutive frames
// (aligned to sequence positions 0.., block_size.., ...) masks int(mask_ratio * g*g) patches chosen
// uniformly at random; by default one cube is shared by the whole batch, as in the reference.
//
// Randomness: the patch choices come from an hrssm::Rng (the world model forks the run seed's
// stream "mask"), not from torch's generator, so masks do not depend on the device or on how many
// latent samples were drawn, and the stream can be checkpointed. Per call only the g*g flags of
// each block cross to the device (576 bytes at paper size); the upsampling is tensor ops.
#pragma once

#include <torch/torch.h>

#include "common/fields.h"
#include "common/rng.h"

namespace hrssm::world {

// The masking keys of the config's `hrssm` block (fields named as its keys) and the image size
// the model gives.
struct CubeMaskOptions {
  double mask_ratio{};       // fraction of grid patches masked per block: int(mask_ratio * g*g)
  int64_t patch_size{};      // nominal; the grid is image_size / patch_size patches per side
  int64_t block_size{};      // frames per temporal block
  bool mask_per_sequence{};  // true: an independent cube for every sequence of the batch
  int64_t image_size{};      // not a config key: the encoder's input side, filled by the model
  CubeMaskOptions();         // configs/configs.yaml's values

  int64_t grid() const;        // patches per side
  int64_t masked_count() const;  // patches masked per block
  void validate() const;       // throws UsageError naming the bad option
};
// hrssm.mask_ratio, patch_size, block_size, mask_per_sequence (part of the hrssm block).
void visit(fields::Visitor& v, CubeMaskOptions& o);

class CubeMaskGenerator {
 public:
  CubeMaskGenerator(const CubeMaskOptions& options, Rng rng);

  // A float mask, 1 = masked, shape (1, T, H, W) when shared (broadcasts over the batch) or
  // (B, T, H, W) per sequence, on `device`. A final partial block (T % block_size != 0) is cut short.
  torch::Tensor sample(int64_t batch, int64_t length, const torch::Device& device);

  // `count` independent patch patterns (count, g, g), 1 = masked; advances the stream.
  torch::Tensor patterns(int64_t count);

  const CubeMaskOptions& options() const { return options_; }
  Rng& rng() { return rng_; }  // for checkpoints (state()/set_state())

 private:
  CubeMaskOptions options_;
  Rng rng_;
  std::vector<float> base_;  // g*g flags, reshuffled in place per block like the reference
};

// Nearest (legacy) upsampling of patterns (..., g, g) to (..., size, size).
torch::Tensor upsample_patches(const torch::Tensor& patterns, int64_t size);

// image (B, T, H, W, C) preprocessed to [-0.5, 0.5]; mask (1 or B, T, H, W): masked pixels
// become 0 (mid-grey), the rest is unchanged.
torch::Tensor apply_cube_mask(const torch::Tensor& image, const torch::Tensor& mask);

}  // namespace hrssm::world
