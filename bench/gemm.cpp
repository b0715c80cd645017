// The linear layers' matrix products at the training step's shapes: LibTorch's (OpenBLAS here)
// against oneDNN's sgemm (nn::linear_wt with cpu_matmul dnnl), microseconds per product (best of
// two timed loops after a warm-up call, so oneDNN's kernels are generated before timing) and each
// one's largest error against a double-precision product, and the rate oneDNN's ran at (GFLOP/s,
// 2 per multiply-add): the ceiling for bench_train_step's gflop_per_s. On CPUs with AVX512_BF16,
// also oneDNN's bfloat16 product (nn::bf16_product: operands rounded to bf16, float32 sums,
// conversions included), its rate and its error against the double-precision product.
//
//   bench_gemm [threads=2]
#include <torch/torch.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <string>
#include <tuple>
#include <vector>

#include "common/process_tuning.h"
#include "nn/bf16_product.h"
#include "nn/matmul.h"

namespace {

using Clock = std::chrono::steady_clock;

template <class F>
double micros_per_call(F f, int reps) {
  f();
  double best = 1e30;
  for (int round = 0; round < 2; ++round) {
    const auto t0 = Clock::now();
    for (int i = 0; i < reps; ++i) f();
    best = std::min(best, std::chrono::duration<double, std::micro>(Clock::now() - t0).count() / reps);
  }
  return best;
}

double max_error(const torch::Tensor& got, const torch::Tensor& ref) {
  return (got.to(torch::kDouble) - ref).abs().max().item<double>();
}

}  // namespace

int main(int argc, char** argv) {
  hrssm::tune_allocator();
  hrssm::configure_blas_threads();
  torch::set_num_threads(argc > 1 ? std::stoi(argv[1]) : 2);
  if (!hrssm::nn::dnnl_available()) {
    std::fprintf(stderr, "bench_gemm: this build has no oneDNN (libdnnl-dev)\n");
    return 2;
  }
  // (rows, in, out): GRU, blocks and stat layers per imagined step (256 / 1024 starts), the heads
  // over the whole horizon (3840 rows), weight gradients over all rows (in = rows), the obs_out
  // embed half of the paper encoder (8192 x 4096).
  const std::vector<std::tuple<int64_t, int64_t, int64_t>> shapes = {
      {256, 512, 768},   {256, 262, 256},     {256, 256, 256},   {3840, 512, 256},  {3840, 256, 255},
      {256, 3840, 256},  {1024, 1024, 1536},  {1024, 1536, 512}, {15360, 1536, 512}, {512, 15360, 1024},
      {1024, 512, 512},  {8192, 4096, 512},   {256, 2304, 256}};
  const bool bf16 = hrssm::nn::cpu_has_bf16_products();
  std::printf("%6s %6s %5s %12s %12s %7s %10s %10s %11s", "rows", "in", "out", "libtorch_us", "dnnl_us", "speedup",
              "err_torch", "err_dnnl", "dnnl_gflops");
  if (bf16) std::printf(" %9s %11s %9s", "bf16_us", "bf16_gflops", "err_bf16");
  std::printf("\n");
  torch::manual_seed(0);
  for (const auto& [m, k, n] : shapes) {
    const torch::Tensor x = torch::randn({m, k});
    const torch::Tensor w = torch::randn({n, k});
    const torch::Tensor ref = torch::mm(x.to(torch::kDouble), w.to(torch::kDouble).t());
    const int reps = std::max(20, static_cast<int>(1e10 / (2.0 * m * n * k)));
    hrssm::nn::set_cpu_matmul(hrssm::nn::CpuMatmul::kBlas);
    const double t_torch = micros_per_call([&] { hrssm::nn::linear_wt(x, w); }, reps);
    const double e_torch = max_error(hrssm::nn::linear_wt(x, w), ref);
    hrssm::nn::set_cpu_matmul(hrssm::nn::CpuMatmul::kDnnl);
    const double t_dnnl = micros_per_call([&] { hrssm::nn::linear_wt(x, w); }, reps);
    const double e_dnnl = max_error(hrssm::nn::linear_wt(x, w), ref);
    const double flop = 2.0 * static_cast<double>(m * n * k);
    std::printf("%6lld %6lld %5lld %12.1f %12.1f %6.2fx %10.2e %10.2e %11.1f", static_cast<long long>(m),
                static_cast<long long>(k), static_cast<long long>(n), t_torch, t_dnnl, t_torch / t_dnnl, e_torch,
                e_dnnl, 1e-3 * flop / t_dnnl);
    if (bf16) {
      const double t_bf16 = micros_per_call([&] { hrssm::nn::bf16_product(x, w); }, reps);
      std::printf(" %9.1f %11.1f %9.2e", t_bf16, 1e-3 * flop / t_bf16, max_error(hrssm::nn::bf16_product(x, w), ref));
    }
    std::printf("\n");
  }
  return 0;
}
