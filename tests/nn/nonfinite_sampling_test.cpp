// Non-finite probabilities are caught before a categorical draw (nn/dist.h): at once on the CPU,
// through a device flag where a per-draw host sync would cost (CUDA; the deferred path is run
// here on CPU tensors). Finite draws are unchanged.
#include <gtest/gtest.h>

#include <limits>

#include "nn/dist.h"

namespace hrssm::nn {
namespace {

const float kNaN = std::numeric_limits<float>::quiet_NaN();
const float kInf = std::numeric_limits<float>::infinity();

TEST(NonFiniteSampling, NaNLogitsThrowBeforeTheDraw) {
  torch::Tensor logits = torch::zeros({2, 3, 4});
  logits[1][2][0] = kNaN;
  const OneHotDist d(logits, /*unimix=*/0.01);
  EXPECT_THROW(d.sample(), NonFiniteLogits);
  try {
    d.sample();
  } catch (const NonFiniteLogits& e) {
    EXPECT_NE(std::string(e.what()).find("NaN or Inf"), std::string::npos) << e.what();
  }
}

TEST(NonFiniteSampling, InfLogitsThrowWithoutUnimixToo) {
  torch::Tensor logits = torch::zeros({5, 4});
  logits[3][1] = kInf;  // softmax: inf - inf = NaN
  EXPECT_THROW(OneHotDist(logits, 0.0).sample(), NonFiniteLogits);
}

TEST(NonFiniteSampling, FiniteDrawsAreTheMultinomialsOwn) {
  const torch::Tensor logits = torch::randn({6, 8, 5});
  const OneHotDist d(logits, 0.01);
  torch::manual_seed(11);
  const torch::Tensor sample = d.sample();
  torch::manual_seed(11);
  const torch::Tensor index = torch::multinomial(d.probs().reshape({-1, 5}), 1, true).reshape({6, 8});
  EXPECT_TRUE(torch::equal(sample.argmax(-1), index));
  EXPECT_TRUE(torch::allclose(sample.sum(-1), torch::ones({6, 8})));  // one-hot (+ p - p)
}

TEST(NonFiniteSampling, DeferredCheckDrawsUniformlyAndReportsAtTheNextCheck) {
  throw_if_nonfinite_sampled();  // nothing pending from other tests
  torch::Tensor probs = torch::full({3, 4}, 0.25);
  probs[0] = torch::tensor({0.7f, 0.1f, 0.1f, 0.1f});
  probs[1][2] = kNaN;
  const torch::Tensor checked = checked_for_sampling(probs, /*defer=*/true);
  EXPECT_TRUE(torch::equal(checked[0], probs[0]));  // finite rows untouched
  EXPECT_TRUE(torch::equal(checked[1], torch::ones({4})));  // the bad row: uniform weights
  EXPECT_TRUE(torch::isfinite(checked).all().item<bool>());
  EXPECT_THROW(throw_if_nonfinite_sampled(), NonFiniteLogits);
  EXPECT_NO_THROW(throw_if_nonfinite_sampled());  // reported once, then cleared
}

TEST(NonFiniteSampling, DeferredCheckOfFiniteRowsReportsNothing) {
  throw_if_nonfinite_sampled();
  const torch::Tensor probs = torch::softmax(torch::randn({7, 3}), -1);
  EXPECT_TRUE(torch::equal(checked_for_sampling(probs, true), probs));
  EXPECT_NO_THROW(throw_if_nonfinite_sampled());
}

TEST(NonFiniteSampling, TheCpuDefaultIsTheImmediateCheck) {
  torch::Tensor probs = torch::full({2, 2}, 0.5);
  probs[0][0] = kInf;
  EXPECT_THROW(checked_for_sampling(probs), NonFiniteLogits);
}

TEST(NonFiniteSampling, DataParallelRanksDeferTheirCpuChecks) {
  throw_if_nonfinite_sampled();
  torch::Tensor logits = torch::zeros({3, 4});
  logits[2][1] = kNaN;
  defer_cpu_sampling_checks(true);
  torch::manual_seed(5);
  {
    const c10::InferenceMode policy;  // a draw of the policy first (its flag outlives the mode) ...
    OneHotDist(logits, 0.01).sample();
  }
  const torch::Tensor sample = OneHotDist(logits, 0.01).sample();  // ... then a training step's: no throw
  defer_cpu_sampling_checks(false);
  EXPECT_TRUE(torch::allclose(sample.slice(0, 0, 2).sum(-1), torch::ones({2})));  // finite rows: one-hot
  // The NaN row's straight-through gradient term stays NaN: its loss is too, and the step is skipped.
  EXPECT_FALSE(torch::isfinite(sample[2]).all().item<bool>());
  EXPECT_THROW(throw_if_nonfinite_sampled(), NonFiniteLogits);      // reported at the check
  EXPECT_THROW(OneHotDist(logits, 0.01).sample(), NonFiniteLogits);  // and immediate again after
  EXPECT_STREQ(NonFiniteLogits().what(),
               "the probabilities of a categorical draw are NaN or Inf (non-finite logits: the network's weights are "
               "no longer finite)");
}

}  // namespace
}  // namespace hrssm::nn
