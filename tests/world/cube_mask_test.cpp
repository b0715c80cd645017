// Cube masking (docs/spec.md §4): geometry, coverage, block structure, determinism, options.
#include <gtest/gtest.h>
#include <torch/torch.h>

#include "common/error.h"
#include "world/cube_mask.h"

namespace hrssm::world {
namespace {

// configs/configs.yaml's masking (patch 10, ratio 0.5, block 4) on 64 px frames.
CubeMaskOptions paper_options() {
  CubeMaskOptions o;
  o.image_size = 64;  // the world model gives the encoder's input size
  return o;
}

CubeMaskGenerator paper_generator(uint64_t seed = 1, bool per_sequence = false) {
  CubeMaskOptions o = paper_options();
  o.mask_per_sequence = per_sequence;
  return CubeMaskGenerator(o, Rng(seed).fork("mask"));
}

// The patch a pixel row falls in, read back from an upsampled identity-like pattern.
TEST(CubeMask, DefaultsAreTheEmbeddedOnes) {
  const CubeMaskOptions o;
  EXPECT_EQ(o.patch_size, config_defaults().get<int64_t>("hrssm.patch_size"));
  EXPECT_EQ(o.patch_size, 10);  // docs/spec.md §4
  EXPECT_DOUBLE_EQ(o.mask_ratio, 0.5);
  EXPECT_EQ(o.block_size, 4);
  EXPECT_FALSE(o.mask_per_sequence);
  EXPECT_EQ(o.image_size, 0);  // not a config key: the world model fills it
  EXPECT_THROW(CubeMaskGenerator(o, Rng(0)), UsageError);
}

TEST(CubeMask, PaperGridIsSixPatchesOfTenOrElevenPixels) {
  const CubeMaskOptions o = paper_options();
  EXPECT_EQ(o.grid(), 6);
  EXPECT_EQ(o.masked_count(), 18);
  // Pattern value = column index, so the upsampled row tells each pixel's source column.
  torch::Tensor cols = torch::arange(6, torch::kFloat32).view({1, 6}).expand({6, 6}).contiguous();
  torch::Tensor up = upsample_patches(cols, 64);
  ASSERT_EQ(up.sizes(), (std::vector<int64_t>{64, 64}));
  const std::vector<int64_t> first_pixel = {0, 11, 22, 32, 43, 54};  // docs/spec.md §4 patch geometry
  for (int64_t p = 0; p < 6; ++p) {
    const int64_t end = p + 1 < 6 ? first_pixel[p + 1] : 64;
    for (int64_t x = first_pixel[p]; x < end; ++x) EXPECT_EQ(up[5][x].item<float>(), p) << "pixel " << x;
  }
}

TEST(CubeMask, SharedCubeHasBlockStructureAndHalfThePatches) {
  CubeMaskGenerator gen = paper_generator();
  torch::Tensor m = gen.sample(16, 64, torch::kCPU);
  ASSERT_EQ(m.sizes(), (std::vector<int64_t>{1, 64, 64, 64}));
  EXPECT_TRUE(((m == 0) | (m == 1)).all().item<bool>());
  // Patch origins sample one pixel of each patch.
  const torch::Tensor origins = torch::tensor({0, 11, 22, 32, 43, 54}, torch::kLong);
  for (int64_t blk = 0; blk < 16; ++blk) {
    const torch::Tensor first = m[0][blk * 4];
    for (int64_t k = 1; k < 4; ++k) EXPECT_TRUE(torch::equal(m[0][blk * 4 + k], first)) << "block " << blk;
    const torch::Tensor patches = first.index_select(0, origins).index_select(1, origins);
    EXPECT_EQ(patches.sum().item<float>(), 18.0f);
    // Each patch is uniform: upsampling the read-back grid reproduces the frame.
    EXPECT_TRUE(torch::equal(upsample_patches(patches, 64), first));
    // Unequal patches: pixel coverage between 47.4% and 52.6% (docs/spec.md §4).
    const double coverage = first.mean().item<double>();
    EXPECT_GE(coverage, 0.4736);
    EXPECT_LE(coverage, 0.5264);
  }
  // Consecutive blocks are drawn independently: not all equal.
  bool differ = false;
  for (int64_t blk = 1; blk < 16; ++blk) differ |= !torch::equal(m[0][blk * 4], m[0][0]);
  EXPECT_TRUE(differ);
}

TEST(CubeMask, EveryPatchIsMaskedHalfTheTime) {
  CubeMaskGenerator gen = paper_generator(7);
  torch::Tensor p = gen.patterns(2000);  // (2000, 6, 6)
  EXPECT_TRUE((p.sum({1, 2}) == 18).all().item<bool>());
  const torch::Tensor freq = p.mean(0);
  EXPECT_LT((freq - 0.5).abs().max().item<float>(), 0.05f);  // ~4.5 sigma at n = 2000
}

TEST(CubeMask, SameSeedSameMaskOtherSeedOtherMask) {
  CubeMaskGenerator a = paper_generator(3), b = paper_generator(3), c = paper_generator(4);
  const torch::Tensor ma = a.sample(2, 8, torch::kCPU);
  EXPECT_TRUE(torch::equal(ma, b.sample(2, 8, torch::kCPU)));
  EXPECT_FALSE(torch::equal(ma, c.sample(2, 8, torch::kCPU)));
  // A fresh cube on every call.
  EXPECT_FALSE(torch::equal(ma, a.sample(2, 8, torch::kCPU)));
}

TEST(CubeMask, PerSequenceCubesDifferAcrossTheBatch) {
  CubeMaskGenerator gen = paper_generator(5, /*per_sequence=*/true);
  torch::Tensor m = gen.sample(3, 8, torch::kCPU);
  ASSERT_EQ(m.sizes(), (std::vector<int64_t>{3, 8, 64, 64}));
  EXPECT_FALSE(torch::equal(m[0], m[1]));
  EXPECT_TRUE(torch::equal(m[2][4], m[2][7]));  // still block-structured per sequence
}

TEST(CubeMask, PartialFinalBlockAndOtherOptions) {
  CubeMaskOptions o;
  o.image_size = 16;
  o.patch_size = 4;      // 4 x 4 grid of exact 4 px patches
  o.mask_ratio = 0.25;   // 4 of 16 patches
  o.block_size = 3;
  CubeMaskGenerator gen(o, Rng(9));
  torch::Tensor m = gen.sample(1, 7, torch::kCPU);  // blocks 0-2, 3-5, 6
  ASSERT_EQ(m.sizes(), (std::vector<int64_t>{1, 7, 16, 16}));
  EXPECT_TRUE(torch::equal(m[0][3], m[0][5]));
  for (int64_t t = 0; t < 7; ++t) EXPECT_FLOAT_EQ(m[0][t].sum().item<float>(), 4 * 16.0f);
}

TEST(CubeMask, ApplySetsMaskedPixelsToMidGrey) {
  torch::Tensor image = torch::full({2, 3, 4, 4, 3}, 0.25f);
  torch::Tensor mask = torch::zeros({1, 3, 4, 4});
  mask[0][1][2][3] = 1.0f;
  torch::Tensor out = apply_cube_mask(image, mask);
  EXPECT_EQ(out.sizes(), image.sizes());
  EXPECT_FLOAT_EQ(out.sum().item<float>(), (image.numel() - 2 * 3) * 0.25f);
  EXPECT_TRUE((out.select(1, 1).select(1, 2).select(1, 3) == 0).all().item<bool>());
}

TEST(CubeMask, BadOptionsAreUsageErrors) {
  EXPECT_NO_THROW(CubeMaskGenerator(paper_options(), Rng(0)));
  CubeMaskOptions o = paper_options();
  o.mask_ratio = 1.5;
  EXPECT_THROW(CubeMaskGenerator(o, Rng(0)), UsageError);
  o = paper_options();
  o.patch_size = 0;
  EXPECT_THROW(CubeMaskGenerator(o, Rng(0)), UsageError);
  o = paper_options();
  o.block_size = 0;
  EXPECT_THROW(CubeMaskGenerator(o, Rng(0)), UsageError);
}

}  // namespace
}  // namespace hrssm::world
