// Matrix products and convolutions in bfloat16 on the CPU, for `precision: bf16` there: the
// linear layers' products and the encoder's and decoder's convolutions through oneDNN's bf16
// kernels, the weights kept in float32 (as DreamerV3's JAX code keeps its parameters),
// everything else in float32. Implemented in nn/matmul.cpp, beside the float32 products.
#pragma once

#include <torch/torch.h>

#include "nn/autocast.h"

namespace hrssm::nn {

// Whether this build and CPU run bfloat16 products natively: oneDNN built in, and the CPU has
// AVX512_BF16 (every CPU with AMX-BF16 has it too; without it oneDNN would emulate bf16, slower
// than float32).
bool cpu_has_bf16_products();

// x2d (M, K) @ w (N, K)^T with both operands rounded to bfloat16 and the products summed in
// float32, float32 out (M, N), through oneDNN's matmul primitive. Float32 CPU inputs; w may be a
// column block of a wider matrix. No autograd. Throws a UsageError where cpu_has_bf16_products() is false.
torch::Tensor bf16_product(const torch::Tensor& x2d, const torch::Tensor& w);

// While alive with `on`, this thread's oneDNN products (nn::linear_wt, linear_wt_over_blocks and
// StepLinear, forward and backward: every product of nn/matmul.h's oneDNN path) run as
// bf16_product does, and nn::conv2d convolves in bfloat16. A weight's bfloat16 copy is made once
// and kept while the weight is unchanged (its version counter) until the outermost scope ends,
// so a recurrence's steps do not round it again. The world model's and the actor-critic's train
// steps hold one for precision bf16 on the CPU. Throws a UsageError when `on` and !cpu_has_bf16_products().
class CpuBf16Products {
 public:
  explicit CpuBf16Products(bool on);
  ~CpuBf16Products();
  CpuBf16Products(const CpuBf16Products&) = delete;
  CpuBf16Products& operator=(const CpuBf16Products&) = delete;

 private:
  bool was_;
};

// Whether this thread's oneDNN products are in bfloat16 now.
bool cpu_bf16_products();

// Whether a model of `precision` on `device` trains with bfloat16 products (precision bf16 on the
// CPU; on CUDA, bf16 is autocast's).
inline bool cpu_bf16_precision(Precision precision, const torch::Device& device) {
  return precision == Precision::kBFloat16 && device.is_cpu();
}

}  // namespace hrssm::nn
