#include <gtest/gtest.h>
#include <torch/torch.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "common/error.h"
#include "nn/layers.h"
#include "nn/norm.h"

using namespace hrssm::nn;

namespace {

// Sets the process-wide choice for one test and restores it after.
class NormChoice {
 public:
  explicit NormChoice(CpuNorm m) : saved_(cpu_norm()) { set_cpu_norm(m); }
  ~NormChoice() { set_cpu_norm(saved_); }

 private:
  CpuNorm saved_;
};

struct Result {
  torch::Tensor y, dx, dw, db;
};

// Output and gradients of (silu of) layer_norm for the output gradient dy, through nn::layer_norm
// with the given choice, or (reference) LibTorch's ops in double precision.
Result run(const torch::Tensor& x0, const torch::Tensor& w0, const torch::Tensor& b0, const torch::Tensor& dy, bool silu,
           bool x_grad, CpuNorm choice, bool reference = false) {
  NormChoice c(choice);
  const auto dt = reference ? torch::kDouble : torch::kFloat;
  torch::Tensor x = x0.to(dt).detach().requires_grad_(x_grad);
  torch::Tensor w = w0.to(dt).detach().requires_grad_(true);
  torch::Tensor b = b0.to(dt).detach().requires_grad_(true);
  torch::Tensor y = silu ? layer_norm_silu(x, w, b, kLayerNormEps) : layer_norm(x, w, b, kLayerNormEps);
  y.backward(dy.to(dt));
  return {y.detach().to(torch::kDouble), x_grad ? x.grad().to(torch::kDouble) : torch::Tensor(),
          w.grad().to(torch::kDouble), b.grad().to(torch::kDouble)};
}

// Largest error against the reference, relative to the reference's largest entry (at least 1).
double rel_err(const torch::Tensor& got, const torch::Tensor& ref) {
  const double scale = std::max(1.0, ref.abs().max().item<double>());
  return (got - ref).abs().max().item<double>() / scale;
}

// The fused result's error against the double-precision reference is at most LibTorch's own float
// ops' (x4), or float noise (1e-5).
void expect_as_close(const torch::Tensor& fused, const torch::Tensor& plain, const torch::Tensor& ref, const char* what) {
  ASSERT_EQ(fused.sizes(), ref.sizes()) << what;
  const double ef = rel_err(fused, ref), ep = rel_err(plain, ref);
  EXPECT_LE(ef, std::max(4.0 * ep, 1e-5)) << what << ": fused " << ef << ", LibTorch " << ep;
}

}  // namespace

TEST(CpuNorm, NamesParseAndUnknownOnesAreRefused) {
  EXPECT_EQ(parse_cpu_norm("auto"), CpuNorm::kFused);
  EXPECT_EQ(parse_cpu_norm("fused"), CpuNorm::kFused);
  EXPECT_EQ(parse_cpu_norm("plain"), CpuNorm::kPlain);
  EXPECT_THROW(parse_cpu_norm("fast"), hrssm::UsageError);
  EXPECT_STREQ(cpu_norm_name(CpuNorm::kFused), "fused");
  EXPECT_STREQ(cpu_norm_name(CpuNorm::kPlain), "plain");
  EXPECT_EQ(cpu_norm(), CpuNorm::kFused);  // the default
}

// The fused kernels against a double-precision LayerNorm(+SiLU): output, input, weight and bias
// gradients, at the networks' widths (channel norms 16-128, blocks 256-1024, the GRU's 3 x deter),
// odd widths (the kernels' tails), one row and many (several threads' chunks; the weight
// gradient's float partials flushed many times), with and without a gradient for the input.
// Each error may be at most that of LibTorch's own float ops (x4), or float noise (1e-5).
TEST(CpuNorm, FusedMatchesLayerNormAndSiluForwardAndBackward) {
  torch::manual_seed(0);
  const std::vector<int64_t> widths = {16, 32, 48, 64, 128, 256, 512, 1536, 1, 3, 7, 17, 33, 129, 515};
  for (const int64_t n : widths) {
    for (const int64_t m : {int64_t{1}, int64_t{5}, std::max<int64_t>(300, 200000 / n)}) {
      // Off-centre, wide-spread rows (LayerNorm's subtraction of the mean matters) and a
      // weight/bias away from 1/0, so every term of the gradient shows.
      const torch::Tensor x = torch::randn({m, n}) * 3.0 + 1.5;
      const torch::Tensor w = torch::randn({n}) * 0.5 + 1.0;
      const torch::Tensor b = torch::randn({n}) * 0.5;
      const torch::Tensor dy = torch::randn({m, n});
      for (const bool silu : {false, true}) {
        for (const bool x_grad : {true, false}) {
          SCOPED_TRACE("n " + std::to_string(n) + " m " + std::to_string(m) + " silu " + std::to_string(silu) +
                       " x_grad " + std::to_string(x_grad));
          const Result ref = run(x, w, b, dy, silu, x_grad, CpuNorm::kPlain, /*reference=*/true);
          const Result plain = run(x, w, b, dy, silu, x_grad, CpuNorm::kPlain);
          const Result fused = run(x, w, b, dy, silu, x_grad, CpuNorm::kFused);
          expect_as_close(fused.y, plain.y, ref.y, "y");
          if (x_grad) expect_as_close(fused.dx, plain.dx, ref.dx, "dx");
          expect_as_close(fused.dw, plain.dw, ref.dw, "dw");
          expect_as_close(fused.db, plain.db, ref.db, "db");
        }
      }
    }
  }
}

// Leading axes and non-contiguous rows (a transposed view, as a permuted NCHW map would be) give
// the same values as LibTorch's ops, and so does a forward without gradient (its own path).
TEST(CpuNorm, AnyShapeStridesAndNoGrad) {
  torch::manual_seed(1);
  const torch::Tensor w = torch::randn({24}), b = torch::randn({24});
  const torch::Tensor x = torch::randn({3, 24, 5}).transpose(1, 2);  // (3, 5, 24), rows strided
  ASSERT_FALSE(x.is_contiguous());
  for (const bool silu : {false, true}) {
    auto f = [&](CpuNorm c) {
      NormChoice choice(c);
      return silu ? layer_norm_silu(x, w, b, kLayerNormEps) : layer_norm(x, w, b, kLayerNormEps);
    };
    const torch::Tensor plain = f(CpuNorm::kPlain), fused = f(CpuNorm::kFused);
    ASSERT_EQ(fused.sizes(), x.sizes());
    EXPECT_TRUE(torch::allclose(fused, plain, 1e-5, 1e-6)) << silu;
    torch::NoGradGuard no_grad;
    const torch::Tensor wg = w.clone().requires_grad_(true);
    NormChoice choice(CpuNorm::kFused);
    const torch::Tensor y = silu ? layer_norm_silu(x, wg, b, kLayerNormEps) : layer_norm(x, wg, b, kLayerNormEps);
    EXPECT_FALSE(y.requires_grad());
    EXPECT_TRUE(torch::allclose(y, plain, 1e-5, 1e-6)) << silu;
  }
}

// The SiLU's exp at the ends of float range: no inf or NaN, and silu's limits (0 and z).
TEST(CpuNorm, SiluAtLargeValuesIsFinite) {
  NormChoice choice(CpuNorm::kFused);
  // One row [-1, 1] normalised to [-1, 1], then scaled by a huge weight and shifted.
  const torch::Tensor x = torch::tensor({-1.0f, 1.0f}).reshape({1, 2});
  for (const float scale : {50.0f, 100.0f, 1e4f, 1e30f}) {
    const torch::Tensor w = torch::full({2}, scale).requires_grad_(true);
    const torch::Tensor b = torch::zeros({2}).requires_grad_(true);
    const torch::Tensor y = layer_norm_silu(x, w, b, 0.0);
    y.sum().backward();
    EXPECT_TRUE(torch::isfinite(y).all().item<bool>()) << scale;
    EXPECT_TRUE(torch::isfinite(w.grad()).all().item<bool>()) << scale;
    EXPECT_NEAR(y[0][0].item<float>(), 0.0f, 1e-6) << scale;
    EXPECT_FLOAT_EQ(y[0][1].item<float>(), scale) << scale;
  }
}

// The weight and bias gradients are sums over per-thread chunks added in a fixed order: the same
// bits on every run.
TEST(CpuNorm, BackwardIsDeterministic) {
  NormChoice choice(CpuNorm::kFused);
  torch::manual_seed(2);
  const torch::Tensor x = torch::randn({50000, 16}), dy = torch::randn({50000, 16});
  std::vector<torch::Tensor> grads;
  for (int i = 0; i < 2; ++i) {
    const torch::Tensor w = torch::ones({16}).requires_grad_(true), b = torch::zeros({16}).requires_grad_(true);
    const torch::Tensor xi = x.clone().requires_grad_(true);
    layer_norm_silu(xi, w, b, kLayerNormEps).backward(dy);
    grads.push_back(torch::cat({xi.grad().flatten(), w.grad(), b.grad()}));
  }
  EXPECT_TRUE(torch::equal(grads[0], grads[1]));
}

// Other dtypes keep LibTorch's ops: a double input gives exactly layer_norm's result.
TEST(CpuNorm, DoubleTakesLibTorchsOps) {
  NormChoice choice(CpuNorm::kFused);
  const torch::Tensor x = torch::randn({4, 16}, torch::kDouble);
  const torch::Tensor w = torch::randn({16}, torch::kDouble), b = torch::randn({16}, torch::kDouble);
  EXPECT_TRUE(torch::equal(layer_norm_silu(x, w, b, kLayerNormEps),
                           torch::silu(torch::layer_norm(x, {16}, w, b, kLayerNormEps))));
}

// The modules that use it: a Block and a ChannelLayerNorm (alone and with its SiLU) on a
// channels-last map (as the encoder makes them) equal their plain versions, values and parameter gradients.
TEST(CpuNorm, BlockAndChannelLayerNormMatchPlain) {
  torch::manual_seed(3);
  Block block(40, 64);
  ChannelLayerNorm cln(16);
  torch::NoGradGuard init;
  block->norm->weight.uniform_(0.5, 1.5);
  block->norm->bias.uniform_(-0.5, 0.5);
  cln->norm->weight.uniform_(0.5, 1.5);
  cln->norm->bias.uniform_(-0.5, 0.5);
  const torch::Tensor in = torch::randn({2, 7, 40});
  const torch::Tensor map = torch::randn({4, 16, 8, 8}).contiguous(torch::MemoryFormat::ChannelsLast);
  std::vector<torch::Tensor> out[2];
  for (const CpuNorm c : {CpuNorm::kPlain, CpuNorm::kFused}) {
    NormChoice choice(c);
    torch::AutoGradMode grad(true);
    for (auto& p : block->parameters()) p.mutable_grad() = torch::Tensor();
    for (auto& p : cln->parameters()) p.mutable_grad() = torch::Tensor();
    const torch::Tensor mi = map.clone().requires_grad_(true);
    const torch::Tensor yb = block(in), yc = cln(mi), ys = cln->forward_silu(mi);
    (yb.square().sum() + (yc * yc.detach().sin()).sum() + (ys * ys.detach().cos()).sum()).backward();
    out[c == CpuNorm::kFused] = {yb.detach(), yc.detach(), ys.detach(), mi.grad(), block->linear->weight.grad(),
                                 block->norm->weight.grad(), block->norm->bias.grad(), cln->norm->weight.grad(),
                                 cln->norm->bias.grad()};
  }
  for (size_t i = 0; i < out[0].size(); ++i)
    EXPECT_TRUE(torch::allclose(out[1][i], out[0][i], 1e-4, 1e-5)) << i << ": " << (out[1][i] - out[0][i]).abs().max();
}

namespace {

struct GruResult {
  torch::Tensor out, dz, dw, db, dh;
};

// h' and its gradients for the output gradient dout, through nn::layer_norm_gru with the given
// choice, or (reference) LibTorch's ops in double precision.
GruResult run_gru(const torch::Tensor& z0, const torch::Tensor& w0, const torch::Tensor& b0, const torch::Tensor& h0,
                  const torch::Tensor& dout, bool z_grad, bool h_grad, CpuNorm choice, bool reference = false) {
  NormChoice c(choice);
  const auto dt = reference ? torch::kDouble : torch::kFloat;
  torch::Tensor z = z0.to(dt).detach().requires_grad_(z_grad);
  torch::Tensor w = w0.to(dt).detach().requires_grad_(true);
  torch::Tensor b = b0.to(dt).detach().requires_grad_(true);
  torch::Tensor h = h0.to(dt).detach().requires_grad_(h_grad);
  torch::Tensor out = layer_norm_gru(z, w, b, kLayerNormEps, h);
  out.backward(dout.to(dt));
  auto grad = [](const torch::Tensor& t, bool want) { return want ? t.grad().to(torch::kDouble) : torch::Tensor(); };
  return {out.detach().to(torch::kDouble), grad(z, z_grad), w.grad().to(torch::kDouble), b.grad().to(torch::kDouble),
          grad(h, h_grad)};
}

}  // namespace

// The fused GRU kernel against the GRU cell's formula (world/gru.h) in double precision: h' and
// the gradients of z, the norm's weight and bias and h, at the RSSM's widths (deter 256, 512),
// small and odd ones (the tails), one row to many (several threads' chunks), each input's gradient
// wanted or not. Errors at most LibTorch's own float ops' (x4), or float noise (1e-5).
TEST(CpuNorm, FusedGruMatchesTheCellsFormulaForwardAndBackward) {
  torch::manual_seed(4);
  for (const int64_t d : {1, 3, 16, 17, 64, 256, 512}) {
    for (const int64_t m : {int64_t{1}, int64_t{5}, std::max<int64_t>(300, 100000 / (3 * d))}) {
      const torch::Tensor z = torch::randn({m, 3 * d}) * 3.0 + 1.5;
      const torch::Tensor w = torch::randn({3 * d}) * 0.5 + 1.0;
      const torch::Tensor b = torch::randn({3 * d}) * 0.5;
      const torch::Tensor h = torch::tanh(torch::randn({m, d}) * 2.0);
      const torch::Tensor dout = torch::randn({m, d});
      for (const bool z_grad : {true, false}) {
        for (const bool h_grad : {true, false}) {
          SCOPED_TRACE("d " + std::to_string(d) + " m " + std::to_string(m) + " z_grad " + std::to_string(z_grad) +
                       " h_grad " + std::to_string(h_grad));
          const GruResult ref = run_gru(z, w, b, h, dout, z_grad, h_grad, CpuNorm::kPlain, /*reference=*/true);
          const GruResult plain = run_gru(z, w, b, h, dout, z_grad, h_grad, CpuNorm::kPlain);
          const GruResult fused = run_gru(z, w, b, h, dout, z_grad, h_grad, CpuNorm::kFused);
          expect_as_close(fused.out, plain.out, ref.out, "h'");
          if (z_grad) expect_as_close(fused.dz, plain.dz, ref.dz, "dz");
          expect_as_close(fused.dw, plain.dw, ref.dw, "dw");
          expect_as_close(fused.db, plain.db, ref.db, "db");
          if (h_grad) expect_as_close(fused.dh, plain.dh, ref.dh, "dh");
        }
      }
    }
  }
}

// Leading axes, an expanded h (the RSSM's initial state is one row broadcast), no gradient (its
// own path), and the tanh's two branches at their split (|r c| = 0.625) and far out, where
// h' = u c + (1 - u) h saturates: all equal to LibTorch's ops.
TEST(CpuNorm, FusedGruShapesExpandedStateAndNoGrad) {
  torch::manual_seed(5);
  const int64_t d = 24;
  const torch::Tensor z = torch::randn({3, 5, 3 * d}) * 4.0;
  const torch::Tensor w = torch::randn({3 * d}) * 2.0, b = torch::randn({3 * d});
  const torch::Tensor h = torch::tanh(torch::randn({1, 1, d})).expand({3, 5, d});
  auto f = [&](CpuNorm c) {
    NormChoice choice(c);
    return layer_norm_gru(z, w, b, kLayerNormEps, h);
  };
  const torch::Tensor plain = f(CpuNorm::kPlain), fused = f(CpuNorm::kFused);
  ASSERT_EQ(fused.sizes(), h.sizes());
  EXPECT_TRUE(torch::allclose(fused, plain, 1e-5, 1e-6)) << (fused - plain).abs().max();
  {
    torch::NoGradGuard no_grad;
    NormChoice choice(CpuNorm::kFused);
    const torch::Tensor y = layer_norm_gru(z, w.clone().requires_grad_(true), b, kLayerNormEps, h);
    EXPECT_FALSE(y.requires_grad());
    EXPECT_TRUE(torch::allclose(y, plain, 1e-5, 1e-6));
  }
  // One row whose candidate pre-activations r * y_c sweep both tanh branches: z = (0, .., 0) for
  // r and u after the norm, c's third equal to values around the split. With w = 1, b = 0 the
  // normalised row is z's standardisation, so set the gates through the bias instead: w = 0.
  const std::vector<float> targets = {-30.0f, -3.0f, -0.626f, -0.624f, -0.1f, -1e-4f, 0.0f,
                                      1e-4f,  0.3f, 0.6249f, 0.6251f, 2.0f,  9.0f,   40.0f};
  const int64_t k = static_cast<int64_t>(targets.size());
  const torch::Tensor zz = torch::randn({1, 3 * k});
  const torch::Tensor ww = torch::zeros({3 * k});
  // r = sigmoid(20) = 1 - 2e-9, so r * y_c ~ y_c; u = sigmoid(40 - 1) ~ 1, so h' ~ tanh(y_c).
  const torch::Tensor bb = torch::cat({torch::full({k}, 20.0f), torch::tensor(targets), torch::full({k}, 40.0f)});
  const torch::Tensor hh = torch::zeros({1, k});
  NormChoice choice(CpuNorm::kFused);
  const torch::Tensor out = layer_norm_gru(zz, ww, bb, kLayerNormEps, hh);
  const torch::Tensor expect = torch::tanh(torch::sigmoid(torch::full({k}, 20.0f)) * torch::tensor(targets));
  for (int64_t i = 0; i < k; ++i) {
    const float e = expect[i].item<float>(), g = out[0][i].item<float>();
    EXPECT_NEAR(g, e, 1e-6f * std::max(1e-3f, std::fabs(e))) << "tanh(" << targets[i] << ")";
  }
}
