// Matrix products of the linear layers on the CPU: LibTorch's (OpenBLAS here) or oneDNN's
// sgemm. Debian 12's OpenBLAS 0.3.21 runs Haswell (AVX2) kernels on every newer x86 CPU (and
// this project's machines pin OPENBLAS_CORETYPE=Haswell, see the README); oneDNN picks its
// kernels from the CPU's feature flags, AVX-512 included, so it is faster at the training step's
// shapes on AVX-512 CPUs (`build/bench/bench_gemm 2`, docs/performance.md), with the same error
// against a double-precision product (tests/nn/matmul_test.cpp checks the error). Beside them:
// the convolutions' entry point (nn::conv2d) and the count of the products' FLOPs.
#pragma once

#include <torch/torch.h>

#include <string>

namespace hrssm::nn {

enum class CpuMatmul { kBlas, kDnnl };

// "auto" (dnnl when the build has oneDNN, else blas) | "dnnl" | "blas"; the config key
// `cpu_matmul`. "dnnl" in a build without oneDNN is a UsageError.
CpuMatmul parse_cpu_matmul(const std::string& name);
const char* cpu_matmul_name(CpuMatmul m);
bool dnnl_available();

// The process-wide choice (default: auto). Set once at start, before any training thread runs.
void set_cpu_matmul(CpuMatmul m);
CpuMatmul cpu_matmul();

// x @ w^T (+ b) over the last axis of x, differentiable in x, w and b (first order only: the
// oneDNN path has no double backward). w is (out, in) and may be a column block of a wider
// matrix (a narrow() along dim 1). Float32 CPU tensors take oneDNN when chosen, everything else (CUDA,
// other dtypes) LibTorch's own product; autocast (nn/autocast.h) is CUDA-only, so it never
// meets the oneDNN path.
torch::Tensor linear_wt(const torch::Tensor& x, const torch::Tensor& w, const torch::Tensor& b = {});

// linear_wt(x, w, b) for an x whose rows are `blocks` stacked in order (x (..., in) equals
// cat(blocks) with each block (rows_k, in)): the backward takes the weight's gradient from the
// blocks, one accumulated product per block, so x is not kept for it. For a stacked copy of
// tensors that live on anyway (the imagination's per-step features, whose stack the critic's
// first layer reads; agent/actor_critic.cpp). Only the blocks' row count is checked against x,
// not their values. On the oneDNN path with contiguous float32 blocks only: otherwise it is
// exactly linear_wt(x, w, b).
torch::Tensor linear_wt_over_blocks(const torch::Tensor& x, const std::vector<torch::Tensor>& blocks,
                                    const torch::Tensor& w, const torch::Tensor& b = {});

// linear_wt for a layer applied at every step of a recurrence (the RSSM's observe loop), with
// its weight's and bias's gradients taken once over the rows of all steps: each step's backward
// computes only its input's gradient and keeps its output's gradient, and the weight's gradient
// is then one product dy^T x over all steps instead of one small product per step plus a sum of
// T weight-sized gradients. The same gradient, summed in another order (float noise).
//
// Build one per forward pass (it collects that pass's steps) while the weight is in use; every
// call must see inputs with the same rows. On the oneDNN path only (float32 CPU, cpu_matmul
// dnnl, gradients recorded and wanted): otherwise each call is exactly linear_wt(x, w, b).
class StepLinear {
 public:
  explicit StepLinear(const torch::Tensor& w, const torch::Tensor& b = {});
  torch::Tensor operator()(const torch::Tensor& x) const;
  bool deferred() const { return !grads_.isNone(); }

 private:
  torch::Tensor w_, b_;  // deferred: views of w and b whose backward computes their gradients
  c10::IValue grads_;    // deferred: the steps' inputs and output gradients; none otherwise
};

// The floating-point operations of the products (matrix products and convolutions, 2 per
// multiply-add), counted while counting is on, so that bench/train_step.cpp can set a step's
// GFLOP/s against bench_gemm's. Every oneDNN sgemm counts itself, forward and backward alike,
// exactly. A product through LibTorch counts at its forward: its own operations, and as many
// again for each gradient its backward will compute (its input's, its weight's: those that
// require grad while grad mode is on).
void set_flop_counting(bool on);
int64_t counted_flops();  // since counting was last turned on
void count_product_flops(int64_t forward_flops, const torch::Tensor& input, const torch::Tensor& weight);
// count_product_flops of a convolution of x by weight (out, in / groups, kh, kw) giving y.
void count_conv_flops(const torch::Tensor& x, const torch::Tensor& weight, const torch::Tensor& y);

// torch::conv2d(x, weight, bias, stride, padding), counted by count_conv_flops. While this thread
// holds CpuBf16Products(true) (nn/bf16_product.h), a float32 CPU x is convolved in bfloat16 by
// LibTorch's oneDNN kernels, forward and backward: x, weight and bias rounded to bfloat16, the
// sums in float32, the output (and the gradients) rounded to bfloat16 and returned as float32,
// as the JAX DreamerV3's bfloat16 compute dtype rounds its activations.
torch::Tensor conv2d(const torch::Tensor& x, const torch::Tensor& weight, const torch::Tensor& bias,
                     int64_t stride, int64_t padding);

}  // namespace hrssm::nn
