// The world model's TensorBoard videos (world/video_pred.h).
#include <gtest/gtest.h>

#include "common/error.h"
#include "hrssm_test_support.h"
#include "world/cube_mask.h"
#include "world/video_pred.h"

namespace hrssm::world {
namespace {

using testing::tiny_batch;
using testing::tiny_model;

constexpr int64_t kSize = 16;

// Rows `band` (0 = truth, 1 = model, 2 = error) of a video, as int (T, H, B*W, 3).
torch::Tensor band(const torch::Tensor& video, int64_t index) {
  return video.narrow(1, index * kSize, kSize).to(torch::kInt);
}

// Sequence `b`'s frames of a (T, H, B*W, 3) band.
torch::Tensor sequence(const torch::Tensor& rows, int64_t b) { return rows.narrow(2, b * kSize, kSize); }

TEST(OpenLoopVideo, StacksTruthModelAndErrorOfTheFirstRows) {
  auto model = tiny_model("dreamerv3");
  const Batch batch = tiny_batch(/*batch=*/3, /*steps=*/8);
  const torch::Tensor video = open_loop_video(*model, batch, /*rows=*/2, /*context=*/3);
  EXPECT_EQ(video.sizes(), (std::vector<int64_t>{8, 3 * kSize, 2 * kSize, 3}));
  EXPECT_EQ(video.scalar_type(), torch::kUInt8);
  // The truth band is the batch's first two sequences, exactly.
  for (int64_t b = 0; b < 2; ++b)
    EXPECT_TRUE(torch::equal(sequence(band(video, 0), b), batch.image[b].to(torch::kInt)));
  // The error band is (model - truth + 1) / 2 on the [0, 255] scale, to rounding.
  const torch::Tensor expected = (band(video, 1) - band(video, 0)).to(torch::kFloat) / 2.0 + 127.5;
  EXPECT_LE((band(video, 2).to(torch::kFloat) - expected).abs().max().item<float>(), 1.0f);
}

TEST(OpenLoopVideo, ImaginedStepsSeeNoImageAfterTheContext) {
  auto model = tiny_model("dreamerv3");
  const Batch batch = tiny_batch(2, 8);
  const torch::Tensor before = open_loop_video(*model, batch, 2, 3);
  Batch later = batch;
  later.image = batch.image.clone();
  later.image.narrow(1, 3, 5).fill_(7);  // frames after the context
  const torch::Tensor after = open_loop_video(*model, later, 2, 3);
  EXPECT_TRUE(torch::equal(band(before, 1), band(after, 1)));  // the whole model band
  Batch earlier = batch;
  earlier.image = batch.image.clone();
  earlier.image.narrow(1, 0, 3).fill_(7);  // the context itself
  const torch::Tensor changed = open_loop_video(*model, earlier, 2, 3);
  EXPECT_FALSE(torch::equal(band(before, 1).narrow(0, 3, 5), band(changed, 1).narrow(0, 3, 5)));
}

TEST(OpenLoopVideo, DrawsNoRandomNumbers) {
  auto model = tiny_model("dreamerv3");
  const Batch batch = tiny_batch(2, 8);
  torch::manual_seed(3);
  const torch::Tensor expected = torch::rand({4});
  torch::manual_seed(3);
  const torch::Tensor first = open_loop_video(*model, batch, 2, 3);
  EXPECT_TRUE(torch::equal(torch::rand({4}), expected));  // the generator did not move
  EXPECT_TRUE(torch::equal(open_loop_video(*model, batch, 2, 3), first));
}

TEST(OpenLoopVideo, NeedsADecoder) {
  auto model = tiny_model("hrssm");
  EXPECT_THROW(open_loop_video(*model, tiny_batch(), 2, 3), UsageError);
  EXPECT_THROW(open_loop_video(*tiny_model("dreamerv3"), tiny_batch(), 0, 3), UsageError);
}

TEST(MaskedInputVideo, ShowsTheNextMaskWithoutMovingTheStream) {
  auto model = tiny_model("hrssm");
  const Batch batch = tiny_batch(2, 8);
  const Rng::State stream = model->mask_generator()->rng().state();
  CubeMaskGenerator copy = *model->mask_generator();
  const torch::Tensor video = masked_input_video(*model, batch, /*rows=*/2);
  EXPECT_EQ(video.sizes(), (std::vector<int64_t>{8, 2 * kSize, 2 * kSize, 3}));
  EXPECT_EQ(model->mask_generator()->rng().state(), stream);
  // The lower band is the batch with the mask the next training step draws: mid-grey (128)
  // where masked, the frame elsewhere.
  const torch::Tensor mask = copy.sample(2, 8, torch::kCPU);  // (1, T, H, W), shared
  const torch::Tensor masked = mask.to(torch::kBool).unsqueeze(-1).expand({2, 8, kSize, kSize, 3});
  const torch::Tensor expected = torch::where(masked, torch::full({}, 128, torch::kInt), batch.image.to(torch::kInt));
  for (int64_t b = 0; b < 2; ++b) {
    EXPECT_TRUE(torch::equal(sequence(band(video, 0), b), batch.image[b].to(torch::kInt)));
    EXPECT_TRUE(torch::equal(sequence(band(video, 1), b), expected[b]));
  }
  EXPECT_GT(mask.sum().item<float>(), 0.0f);
  EXPECT_THROW(masked_input_video(*tiny_model("dreamerv3"), batch), UsageError);
}

}  // namespace
}  // namespace hrssm::world
