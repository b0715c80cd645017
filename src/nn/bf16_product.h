// Matrix products in bfloat16 on the CPU: the first piece of `precision: bf16` there (the
// products through oneDNN's bf16 kernels, weights kept in float32 as DreamerV3's JAX code keeps
// its parameters). Implemented in nn/matmul.cpp, beside the float32 products.
#pragma once

#include <torch/torch.h>

namespace hrssm::nn {

// Whether this build and CPU run bfloat16 products natively: oneDNN built in, and the CPU has
// AVX512_BF16 (every CPU with AMX-BF16 has it too; without it oneDNN would emulate bf16, slower
// than float32).
bool cpu_has_bf16_products();

// x2d (M, K) @ w (N, K)^T with both operands rounded to bfloat16 and the products summed in
// float32, float32 out (M, N), through oneDNN's matmul primitive. Float32 CPU inputs; w may be a
// column block of a wider matrix. No autograd. Throws a UsageError where cpu_has_bf16_products() is false.
torch::Tensor bf16_product(const torch::Tensor& x2d, const torch::Tensor& w);

}  // namespace hrssm::nn
