#include <gtest/gtest.h>
#include <torch/torch.h>

#include <cmath>
#include <tuple>
#include <vector>

#include "common/error.h"
#include "nn/bf16_product.h"
#include "nn/conv_transpose.h"
#include "nn/matmul.h"

using namespace hrssm::nn;

namespace {

// Sets the process-wide choice for one test and restores it after.
class MatmulChoice {
 public:
  explicit MatmulChoice(CpuMatmul m) : saved_(cpu_matmul()) { set_cpu_matmul(m); }
  ~MatmulChoice() { set_cpu_matmul(saved_); }

 private:
  CpuMatmul saved_;
};

double max_abs(const torch::Tensor& t) { return t.abs().max().item<double>(); }

}  // namespace

TEST(CpuMatmul, NamesParseAndUnknownOnesAreRefused) {
  EXPECT_EQ(parse_cpu_matmul("blas"), CpuMatmul::kBlas);
  EXPECT_EQ(parse_cpu_matmul("auto"), dnnl_available() ? CpuMatmul::kDnnl : CpuMatmul::kBlas);
  if (dnnl_available()) {
    EXPECT_EQ(parse_cpu_matmul("dnnl"), CpuMatmul::kDnnl);
  } else {
    EXPECT_THROW(parse_cpu_matmul("dnnl"), hrssm::UsageError);
  }
  EXPECT_THROW(parse_cpu_matmul("mkl"), hrssm::UsageError);
  EXPECT_STREQ(cpu_matmul_name(CpuMatmul::kDnnl), "dnnl");
}

// The products of the training step (small and paper sizes: GRU, blocks, heads over the
// imagined horizon, the weight gradients over all rows) against a double-precision product.
// A GEMM kernel that miscomputes on this CPU (the reason OPENBLAS_CORETYPE is pinned) shows as
// an error many orders above float rounding; the bound is float rounding of a K-term sum.
TEST(CpuMatmul, DnnlProductsAtTheStepShapesMatchADoublePrecisionProduct) {
  if (!dnnl_available()) GTEST_SKIP() << "built without oneDNN";
  MatmulChoice dnnl(CpuMatmul::kDnnl);
  torch::manual_seed(0);
  const std::vector<std::tuple<int64_t, int64_t, int64_t>> shapes = {
      {256, 512, 768}, {256, 262, 256}, {3840, 512, 255}, {256, 3840, 256},
      {1024, 1536, 512}, {1024, 1030, 512}, {512, 2304, 33}, {7, 5, 3}};
  for (const auto& [m, k, n] : shapes) {
    const torch::Tensor x = torch::randn({m, k});
    const torch::Tensor w = torch::randn({n, k});
    const torch::Tensor b = torch::randn({n});
    const torch::Tensor ref = torch::addmm(b.to(torch::kDouble), x.to(torch::kDouble), w.to(torch::kDouble).t());
    const torch::Tensor got = linear_wt(x, w, b);
    ASSERT_EQ(got.sizes(), ref.sizes());
    // Entries of ref are ~sqrt(k); float rounding of the sum grows like sqrt(k) * eps * that.
    const double bound = 8.0 * std::sqrt(static_cast<double>(k)) * 1.2e-7 * std::sqrt(static_cast<double>(k));
    EXPECT_LT(max_abs(got.to(torch::kDouble) - ref), bound) << m << "x" << k << "x" << n;
  }
}

TEST(CpuMatmul, DnnlForwardAndBackwardEqualLibTorchsLinear) {
  if (!dnnl_available()) GTEST_SKIP() << "built without oneDNN";
  MatmulChoice dnnl(CpuMatmul::kDnnl);
  torch::manual_seed(1);
  // 3-D input; the weight a column block of a wider matrix (as the RSSM's obs_out halves).
  const torch::Tensor wide = torch::randn({24, 40}, torch::requires_grad());
  const torch::Tensor x = torch::randn({3, 5, 16}, torch::requires_grad());
  const torch::Tensor b = torch::randn({24}, torch::requires_grad());
  const torch::Tensor dy = torch::randn({3, 5, 24});
  for (bool with_bias : {true, false}) {
    const torch::Tensor w = wide.narrow(1, 10, 16);
    const torch::Tensor bias = with_bias ? b : torch::Tensor();
    const auto grads_of = [&](const torch::Tensor& y) {
      return torch::autograd::grad({y}, {x, wide, b}, {dy}, /*retain_graph=*/false, /*create_graph=*/false,
                                   /*allow_unused=*/true);
    };
    const torch::Tensor y = linear_wt(x, w, bias);
    const torch::Tensor y_ref = torch::linear(x, w, bias);
    EXPECT_TRUE(torch::allclose(y, y_ref, 1e-5, 1e-5));
    const auto g = grads_of(y);
    const auto g_ref = grads_of(torch::linear(x, w, bias));
    EXPECT_TRUE(torch::allclose(g[0], g_ref[0], 1e-5, 1e-5)) << "dx, bias " << with_bias;
    EXPECT_TRUE(torch::allclose(g[1], g_ref[1], 1e-5, 1e-5)) << "dw, bias " << with_bias;
    // Only the block's columns get a gradient.
    EXPECT_EQ(max_abs(g[1].narrow(1, 0, 10)), 0.0);
    if (with_bias) {
      EXPECT_TRUE(torch::allclose(g[2], g_ref[2], 1e-5, 1e-5));
    } else {
      EXPECT_FALSE(g[2].defined());
    }
  }
  // A one-row weight whose row stride is 1: LibTorch calls it contiguous (the stride of a
  // size-1 axis is free), dnnl_sgemm needs a row stride of at least a row.
  const torch::Tensor column = torch::randn({16}).as_strided({1, 16}, {1, 1});
  ASSERT_TRUE(column.is_contiguous());
  ASSERT_EQ(column.stride(0), 1);
  const torch::Tensor rows16 = torch::randn({4, 16});
  EXPECT_TRUE(torch::allclose(linear_wt(rows16, column), torch::linear(rows16, column), 1e-5, 1e-5));
  // An input without gradient (the embed of a frozen branch): only the weight's is computed.
  const torch::Tensor plain = torch::randn({6, 16});
  const torch::Tensor w = wide.narrow(1, 0, 16);
  const torch::Tensor gw = torch::autograd::grad({linear_wt(plain, w).sum()}, {wide})[0];
  const torch::Tensor gw_ref = torch::autograd::grad({torch::linear(plain, w).sum()}, {wide})[0];
  EXPECT_TRUE(torch::allclose(gw, gw_ref, 1e-5, 1e-5));
}

TEST(CpuMatmul, BlasChoiceIsLibTorchsOwnProduct) {
  MatmulChoice blas(CpuMatmul::kBlas);
  torch::manual_seed(2);
  const torch::Tensor x = torch::randn({64, 48});
  const torch::Tensor w = torch::randn({32, 48});
  const torch::Tensor b = torch::randn({32});
  EXPECT_TRUE(torch::equal(linear_wt(x, w, b), torch::linear(x, w, b)));
}

namespace {

// A tanh recurrence h_t = tanh(W [x_t, h_{t-1}] + b) over T steps with the product taken by
// `product`; returns every h_t. The weight is used at every step, as the RSSM's observe loop uses
// its GRU's.
template <class Product>
std::vector<torch::Tensor> recurrence(const Product& product, const torch::Tensor& xs, const torch::Tensor& h0) {
  std::vector<torch::Tensor> hs;
  torch::Tensor h = h0;
  for (int64_t t = 0; t < xs.size(0); ++t) {
    h = torch::tanh(product(torch::cat({xs[t], h}, -1)));
    hs.push_back(h);
  }
  return hs;
}

}  // namespace

// StepLinear's gradients (weight and bias once over all steps' rows, inputs per step) equal
// the per-step linear_wt's, for a loss on every step and for one that reaches only the first
// steps, and a second backward over a retained graph gets its own (not twice the) gradient.
TEST(CpuMatmul, StepLinearGradientsEqualPerStepProducts) {
  if (!dnnl_available()) GTEST_SKIP() << "built without oneDNN";
  MatmulChoice dnnl(CpuMatmul::kDnnl);
  torch::manual_seed(3);
  const int64_t steps = 6, rows = 5, in = 7, hidden = 9;
  const torch::Tensor wide = torch::randn({hidden, in + hidden + 4}, torch::requires_grad());
  const torch::Tensor b = torch::randn({hidden}, torch::requires_grad());
  const torch::Tensor xs = torch::randn({steps, rows, in}, torch::requires_grad());
  const torch::Tensor h0 = torch::randn({rows, hidden}, torch::requires_grad());
  const torch::Tensor dys = torch::randn({steps, rows, hidden});
  // w: a column block of a wider weight, as the RSSM's obs_out deter block.
  const auto w_of = [&] { return wide.narrow(1, 2, in + hidden); };
  for (const int64_t used : {steps, int64_t{2}}) {
    const auto loss_of = [&](const std::vector<torch::Tensor>& hs) {
      torch::Tensor loss = torch::zeros({});
      for (int64_t t = 0; t < used; ++t) loss = loss + (hs[t] * dys[t]).sum();
      return loss;
    };
    const auto plain_hs = recurrence([&](const torch::Tensor& x) { return linear_wt(x, w_of(), b); }, xs, h0);
    const auto ref = torch::autograd::grad({loss_of(plain_hs)}, {wide, b, xs, h0});
    const StepLinear step(w_of(), b);
    ASSERT_TRUE(step.deferred());
    const auto hs = recurrence(step, xs, h0);
    for (int64_t t = 0; t < steps; ++t) EXPECT_TRUE(torch::allclose(hs[t], plain_hs[t], 1e-6, 1e-6)) << t;
    const torch::Tensor loss = loss_of(hs);
    for (int pass = 0; pass < 2; ++pass) {
      const auto got = torch::autograd::grad({loss}, {wide, b, xs, h0}, {}, /*retain_graph=*/pass == 0);
      for (size_t i = 0; i < got.size(); ++i)
        EXPECT_TRUE(torch::allclose(got[i], ref[i], 1e-5, 1e-6)) << "input " << i << ", steps used " << used << ", pass " << pass;
      // Columns outside the block get none.
      EXPECT_EQ(max_abs(got[0].narrow(1, 0, 2)), 0.0);
      EXPECT_GT(max_abs(got[0]), 0.1);
    }
  }
  // The input's gradient alone: the steps keep nothing for a weight that is not asked for, so a
  // later backward for the weight is not doubled.
  const StepLinear step(w_of(), b);
  const torch::Tensor loss = recurrence(step, xs, h0).back().sum();
  torch::autograd::grad({loss}, {xs}, {}, /*retain_graph=*/true);
  const torch::Tensor gw = torch::autograd::grad({loss}, {wide})[0];
  const auto plain = recurrence([&](const torch::Tensor& x) { return linear_wt(x, w_of(), b); }, xs, h0);
  EXPECT_TRUE(torch::allclose(gw, torch::autograd::grad({plain.back().sum()}, {wide})[0], 1e-5, 1e-6));

  // A frozen weight with a trainable bias: the bias's gradient over all steps, the input's per
  // step (the steps keep no inputs for a weight gradient nobody takes).
  const torch::Tensor frozen = w_of().detach();
  const StepLinear bias_only(frozen, b);
  ASSERT_TRUE(bias_only.deferred());
  const auto plain_b = recurrence([&](const torch::Tensor& x) { return linear_wt(x, frozen, b); }, xs, h0);
  const auto want = torch::autograd::grad({(plain_b.back() * dys[0]).sum()}, {b, xs});
  const auto got = torch::autograd::grad({(recurrence(bias_only, xs, h0).back() * dys[0]).sum()}, {b, xs});
  for (size_t i = 0; i < got.size(); ++i) EXPECT_TRUE(torch::allclose(got[i], want[i], 1e-5, 1e-6)) << i;
}

// linear_wt_over_blocks: the product and every gradient of linear_wt on the stacked rows, with
// the weight's gradient read from the blocks. The stack is neither kept nor read by the backward:
// zeroing it in place after the forward changes nothing (a kept stack would fail autograd's
// version check, a read one would give a zero weight gradient).
TEST(CpuMatmul, LinearOverBlocksTakesTheWeightGradientFromTheBlocks) {
  if (!dnnl_available()) GTEST_SKIP() << "built without oneDNN";
  MatmulChoice dnnl(CpuMatmul::kDnnl);
  torch::manual_seed(5);
  const torch::Tensor w = torch::randn({6, 5}, torch::requires_grad());
  const torch::Tensor b = torch::randn({6}, torch::requires_grad());
  const torch::Tensor x0 = torch::randn({4, 5}, torch::requires_grad());
  const torch::Tensor x1 = torch::randn({4, 5}, torch::requires_grad());
  const torch::Tensor x2 = torch::randn({4, 5}, torch::requires_grad());
  const torch::Tensor dy = torch::randn({3, 4, 6});
  const std::vector<torch::Tensor> blocks{x0 * 2, x1 * 2, x2 * 2};  // non-leaf, as the imagination's
  const auto ref = torch::autograd::grad({(linear_wt(torch::stack(blocks, 0), w, b) * dy).sum()}, {w, b, x0, x1, x2});
  torch::Tensor stacked = torch::stack(blocks, 0);
  const torch::Tensor y = linear_wt_over_blocks(stacked, blocks, w, b);
  EXPECT_TRUE(torch::allclose(y, linear_wt(stacked, w, b), 1e-6, 1e-6));
  {
    torch::NoGradGuard no_grad;
    stacked.zero_();
  }
  const auto got = torch::autograd::grad({(y * dy).sum()}, {w, b, x0, x1, x2});
  for (size_t i = 0; i < got.size(); ++i) EXPECT_TRUE(torch::allclose(got[i], ref[i], 1e-5, 1e-6)) << i;
  EXPECT_GT(max_abs(got[0]), 0.1);
  // Blocks that do not add up to x's rows are refused.
  EXPECT_THROW(linear_wt_over_blocks(torch::stack(blocks, 0), {blocks[0], blocks[1]}, w, b), c10::Error);
}

// Without a gradient to take (a frozen weight, no-grad mode) or off the oneDNN path, StepLinear
// is linear_wt itself.
TEST(CpuMatmul, StepLinearIsThePlainProductWhenNothingIsDeferred) {
  torch::manual_seed(4);
  const torch::Tensor x = torch::randn({4, 6});
  const torch::Tensor w = torch::randn({3, 6});
  const torch::Tensor b = torch::randn({3});
  EXPECT_FALSE(StepLinear(w, b).deferred());  // no gradient wanted
  {
    torch::NoGradGuard no_grad;
    EXPECT_FALSE(StepLinear(w.clone().requires_grad_(), b).deferred());
  }
  {
    MatmulChoice blas(CpuMatmul::kBlas);
    const torch::Tensor wg = w.clone().requires_grad_();
    const StepLinear step(wg, b);
    EXPECT_FALSE(step.deferred());
    EXPECT_TRUE(torch::equal(step(x), torch::linear(x, wg, b)));
  }
  if (dnnl_available()) {
    MatmulChoice dnnl(CpuMatmul::kDnnl);
    EXPECT_TRUE(StepLinear(w.clone().requires_grad_()).deferred());
    EXPECT_TRUE(torch::equal(StepLinear(w)(x), linear_wt(x, w)));
  }
}

namespace {

// Counts the products' operations for one scope.
struct FlopCounting {
  FlopCounting() { set_flop_counting(true); }
  ~FlopCounting() { set_flop_counting(false); }
};

}  // namespace

// 2 * rows * in * out per product: the forward's, then one for dx and one for dw in the backward.
TEST(FlopCount, OneDnnProductsCountTheirForwardAndEachGradientTheBackwardComputes) {
  if (!dnnl_available()) GTEST_SKIP() << "built without oneDNN";
  MatmulChoice dnnl(CpuMatmul::kDnnl);
  const int64_t product = 2 * (5 * 7) * 6 * 3;  // x (5, 7, 6), w (3, 6)
  const torch::Tensor w = torch::randn({3, 6}).requires_grad_();
  {
    FlopCounting counting;
    const torch::Tensor x = torch::randn({5, 7, 6}).requires_grad_();
    const torch::Tensor y = linear_wt(x, w);
    EXPECT_EQ(counted_flops(), product);
    y.sum().backward();
    EXPECT_EQ(counted_flops(), 3 * product);
  }
  {
    FlopCounting counting;  // restarts at 0; an input without grad gets no dx
    linear_wt(torch::randn({5, 7, 6}), w).sum().backward();
    EXPECT_EQ(counted_flops(), 2 * product);
  }
  linear_wt(torch::randn({5, 7, 6}), w);  // counting off
  EXPECT_EQ(counted_flops(), 2 * product);
}

// LibTorch's product counts its backward at the forward, from what requires grad.
TEST(FlopCount, LibTorchProductsCountTheGradientsTheyWillNeedAtTheirForward) {
  MatmulChoice blas(CpuMatmul::kBlas);
  const int64_t product = 2 * 4 * 6 * 3;
  const torch::Tensor x = torch::randn({4, 6}).requires_grad_(), w = torch::randn({3, 6}).requires_grad_();
  FlopCounting counting;
  linear_wt(x, w);
  EXPECT_EQ(counted_flops(), 3 * product);
  linear_wt(x.detach(), w);
  EXPECT_EQ(counted_flops(), 5 * product);
  {
    torch::NoGradGuard no_grad;
    linear_wt(x, w);
  }
  EXPECT_EQ(counted_flops(), 6 * product);
}

// The encoder's k4 s2 convolution: 2 * (output values) * in * 4 * 4 for the forward; and the
// decoder's transposed one as the 2x2 phase convolution it runs: 4 * out phase channels over
// (H + 1) x (W + 1) windows of in x 2 x 2 taps.
TEST(FlopCount, ConvolutionsCountTheirOutputTimesTheirTaps) {
  const torch::Tensor x = torch::randn({2, 3, 8, 8}).requires_grad_();
  const torch::Tensor w = torch::randn({5, 3, 4, 4}).requires_grad_();
  FlopCounting counting;
  const torch::Tensor y = torch::conv2d(x, w, {}, 2, 1);
  count_conv_flops(x.detach(), w, y);  // the image: no dx
  EXPECT_EQ(counted_flops(), 2 * (2 * 5 * 4 * 4 * 3 * 16) * 2);
  set_flop_counting(true);
  const torch::Tensor wt = torch::randn({3, 5, 4, 4}).requires_grad_();  // (in, out, 4, 4)
  const torch::Tensor up = conv_transpose_k4s2p1(x, wt, {});
  EXPECT_EQ(up.sizes(), (std::vector<int64_t>{2, 5, 16, 16}));
  EXPECT_EQ(counted_flops(), 2 * (2 * (4 * 5) * 9 * 9 * 3 * 4) * 3);
}

// Both operands rounded to bfloat16, the products summed in float32: equal to a double-precision
// product of the rounded operands within float32 summation noise, and within bfloat16's rounding
// (8 bits of mantissa) of the float32 product.
TEST(Bf16Product, IsTheProductOfTheRoundedOperandsInFloat32) {
  if (!cpu_has_bf16_products()) {
    EXPECT_THROW(bf16_product(torch::randn({2, 3}), torch::randn({4, 3})), hrssm::UsageError);
    GTEST_SKIP() << "no bfloat16 products on this CPU or build";
  }
  torch::manual_seed(5);
  for (const auto& [m, k, n] : std::vector<std::tuple<int64_t, int64_t, int64_t>>{{1, 7, 3}, {256, 512, 768}, {33, 65, 17}}) {
    const torch::Tensor x = torch::randn({m, k}), wide = torch::randn({n, k + 5});
    const torch::Tensor w = wide.narrow(1, 2, k);  // a column block, as obs_out's deter half
    const torch::Tensor y = bf16_product(x, w);
    ASSERT_EQ(y.sizes(), (std::vector<int64_t>{m, n}));
    EXPECT_EQ(y.scalar_type(), torch::kFloat);
    const torch::Tensor rounded = torch::mm(x.to(torch::kBFloat16).to(torch::kDouble),
                                            w.to(torch::kBFloat16).to(torch::kDouble).t());
    const torch::Tensor exact = torch::mm(x.to(torch::kDouble), w.to(torch::kDouble).t());
    const double scale = std::sqrt(static_cast<double>(k));  // each entry's typical size
    EXPECT_LT(max_abs(y.to(torch::kDouble) - rounded), 1e-5 * scale) << m << "x" << k << "x" << n;
    EXPECT_LT(max_abs(y.to(torch::kDouble) - exact), 3e-2 * scale) << m << "x" << k << "x" << n;
    EXPECT_GT(max_abs(y.to(torch::kDouble) - exact), 1e-5 * scale) << "no bfloat16 rounding seen";
  }
}

// Inside the scope every oneDNN product of nn/matmul.h is bf16_product's, forward and backward
// (the scope is read when each product runs, and the backward runs inside it here, as in the
// train steps); outside it, the float32 product again.
TEST(Bf16Product, TheScopeRoutesTheLayersProductsThroughIt) {
  if (!cpu_has_bf16_products() || !dnnl_available()) {
    EXPECT_THROW(CpuBf16Products(true), hrssm::UsageError);
    GTEST_SKIP() << "no bfloat16 products on this CPU or build";
  }
  MatmulChoice dnnl(CpuMatmul::kDnnl);
  torch::manual_seed(6);
  const torch::Tensor x0 = torch::randn({64, 96}), w0 = torch::randn({48, 96}), dy = torch::randn({64, 48});
  const auto grads = [&](bool bf16) {
    const CpuBf16Products scope(bf16);
    EXPECT_EQ(cpu_bf16_products(), bf16);
    const torch::Tensor x = x0.clone().requires_grad_(), w = w0.clone().requires_grad_();
    const torch::Tensor y = linear_wt(x, w);
    y.backward(dy);
    return std::make_tuple(y.detach(), x.grad(), w.grad());
  };
  const auto [y16, dx16, dw16] = grads(true);
  EXPECT_FALSE(cpu_bf16_products());  // the scope restored
  const auto [y32, dx32, dw32] = grads(false);
  EXPECT_TRUE(torch::equal(y16, bf16_product(x0, w0)));
  // The backward's products read their operands in other layouts: the same sums, maybe in another order.
  EXPECT_LT(max_abs(dx16 - bf16_product(dy, w0.t())), 1e-4);
  EXPECT_LT(max_abs(dw16 - bf16_product(dy.t().contiguous(), x0.t())), 1e-4);
  EXPECT_FALSE(torch::equal(y16, y32));
  const double size = std::sqrt(96.0);
  EXPECT_LT(max_abs(y16 - y32), 3e-2 * size);
  EXPECT_LT(max_abs(dw16 - dw32), 3e-2 * std::sqrt(64.0) * 2);
}

namespace {

// Whether every element of a float32 tensor is a bfloat16 value (what a bfloat16 result gives).
bool bf16_valued(const torch::Tensor& t) { return torch::equal(t, t.to(torch::kBFloat16).to(torch::kFloat)); }

}  // namespace

// nn::conv2d is torch::conv2d outside the scope; inside it, the convolution of the operands
// rounded to bfloat16 with its output and gradients rounded to bfloat16, in the maps' layout.
TEST(Bf16Conv, TheScopeConvolvesInBfloat16ForwardAndBackward) {
  torch::manual_seed(7);
  const torch::Tensor x0 = torch::randn({4, 16, 16, 8}).permute({0, 3, 1, 2});  // NHWC memory, as the encoder's
  const torch::Tensor w0 = torch::randn({16, 8, 4, 4}).contiguous(torch::MemoryFormat::ChannelsLast);
  const torch::Tensor b0 = torch::randn({16}), dy = torch::randn({4, 16, 8, 8});
  const auto run = [&](bool bf16) {
    const CpuBf16Products scope(bf16);
    const torch::Tensor x = x0.clone().requires_grad_(), w = w0.clone().requires_grad_(), b = b0.clone().requires_grad_();
    const torch::Tensor y = conv2d(x, w, b, 2, 1);
    y.backward(dy);
    return std::make_tuple(y.detach(), x.grad(), w.grad());
  };
  const auto [y32, dx32, dw32] = run(false);
  EXPECT_TRUE(torch::equal(y32, torch::conv2d(x0, w0, b0, 2, 1)));
  if (!cpu_has_bf16_products()) {
    EXPECT_THROW(CpuBf16Products(true), hrssm::UsageError);
    GTEST_SKIP() << "no bfloat16 products on this CPU or build";
  }
  const auto [y16, dx16, dw16] = run(true);
  EXPECT_EQ(y16.scalar_type(), torch::kFloat);
  EXPECT_TRUE(y16.is_contiguous(torch::MemoryFormat::ChannelsLast));
  EXPECT_TRUE(bf16_valued(y16) && bf16_valued(dx16) && bf16_valued(dw16));
  const auto round = [](const torch::Tensor& t) { return t.to(torch::kBFloat16).to(torch::kDouble); };
  const torch::Tensor rounded = torch::conv2d(round(x0), round(w0), round(b0), 2, 1);
  // Output rounding: half a bfloat16 ulp (at most 2^-8 of each element: 8 significant bits),
  // plus the float32 sums' own error.
  EXPECT_LT(((y16.to(torch::kDouble) - rounded).abs() - rounded.abs() * std::ldexp(1.0, -8)).max().item<double>(), 1e-4);
  EXPECT_FALSE(torch::equal(y16, y32));
  const auto rel = [](const torch::Tensor& a, const torch::Tensor& b) { return ((a - b).norm() / b.norm()).item<double>(); };
  EXPECT_LT(rel(y16, y32), 1e-2);
  EXPECT_LT(rel(dx16, dx32), 1e-2);
  EXPECT_LT(rel(dw16, dw32), 1e-2);
  EXPECT_GT(rel(dw16, dw32), 0.0);
}

// The decoder's transposed convolution runs its phase convolution through nn::conv2d.
TEST(Bf16Conv, TheTransposedConvolutionFollowsTheScope) {
  if (!cpu_has_bf16_products()) GTEST_SKIP() << "no bfloat16 products on this CPU or build";
  torch::manual_seed(8);
  const torch::Tensor x = torch::randn({2, 8, 6, 6}), w = torch::randn({8, 4, 4, 4}), b = torch::randn({4});
  const torch::Tensor y32 = conv_transpose_k4s2p1(x, w, b);
  const CpuBf16Products scope(true);
  const torch::Tensor y16 = conv_transpose_k4s2p1(x, w, b);
  EXPECT_TRUE(bf16_valued(y16));
  EXPECT_FALSE(torch::equal(y16, y32));
  EXPECT_LT(((y16 - y32).norm() / y32.norm()).item<double>(), 1e-2);
}

// Inside the scope a weight is rounded to bfloat16 once and its copy reused while the weight is
// unchanged; an in-place update (the optimiser's, the EMA's) is seen by the next product.
TEST(Bf16Product, AWeightsRoundedCopyFollowsItsInPlaceUpdates) {
  if (!cpu_has_bf16_products() || !dnnl_available()) GTEST_SKIP() << "no bfloat16 products on this CPU or build";
  MatmulChoice dnnl(CpuMatmul::kDnnl);
  torch::manual_seed(9);
  const torch::Tensor x = torch::randn({32, 40});
  torch::Tensor w = torch::randn({24, 45}).requires_grad_();
  const CpuBf16Products scope(true);
  const torch::Tensor block = w.narrow(1, 3, 40);  // a column block has its own copy
  const torch::Tensor y1 = linear_wt(x, block).detach();
  EXPECT_TRUE(torch::equal(y1, bf16_product(x, block.detach())));
  EXPECT_TRUE(torch::equal(linear_wt(x, block).detach(), y1));  // the kept copy
  {
    torch::NoGradGuard no_grad;
    w.add_(1.0);
  }
  const torch::Tensor y2 = linear_wt(x, block).detach();
  EXPECT_FALSE(torch::equal(y2, y1));
  EXPECT_TRUE(torch::equal(y2, bf16_product(x, block.detach())));
  torch::optim::Adam adam({w}, torch::optim::AdamOptions(0.5));
  w.mutable_grad() = torch::ones_like(w);
  adam.step();
  EXPECT_TRUE(torch::equal(linear_wt(x, block).detach(), bf16_product(x, block.detach())));
  EXPECT_FALSE(torch::equal(linear_wt(x, block).detach(), y2));
}
