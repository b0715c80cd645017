// LayerNorm over the last axis, alone or fused with the SiLU (or the GRU gates) after it, as
// hand-written CPU kernels (forward and backward) in place of LibTorch's. LibTorch 1.13's CPU
// LayerNorm backward is slow on short rows (the encoder's first LayerNorm has 16 channels), and
// Linear -> LayerNorm -> SiLU runs as two ops with two backward passes, each reading and writing
// every activation; the fused op also saves only its input for the backward (LayerNorm + SiLU
// save the input and the normalised values). docs/performance.md, "What the CPU path does".
#pragma once

#include <torch/torch.h>

#include <string>

namespace hrssm::nn {

enum class CpuNorm { kFused, kPlain };

// "auto" (= fused) | "fused" | "plain" (LibTorch's layer_norm and silu); the config key
// `cpu_norm`. Anything else is a UsageError.
CpuNorm parse_cpu_norm(const std::string& name);
const char* cpu_norm_name(CpuNorm m);

// The process-wide choice (default: fused). Set once at start, before any training thread runs.
void set_cpu_norm(CpuNorm m);
CpuNorm cpu_norm();

// layer_norm(x) over the last axis (size of w and b), affine, the given eps; layer_norm_silu is
// silu(layer_norm(x)). Differentiable in x, w and b, first order only (no double backward: the
// project never differentiates twice through a network). Float32 CPU tensors with the fused
// choice take the hand-written kernels; everything else (CUDA, other dtypes, plain) LibTorch's
// own ops. Equal to LibTorch's within float noise (tests/nn/norm_test.cpp).
torch::Tensor layer_norm(const torch::Tensor& x, const torch::Tensor& w, const torch::Tensor& b, double eps);
torch::Tensor layer_norm_silu(const torch::Tensor& x, const torch::Tensor& w, const torch::Tensor& b, double eps);

// The layer-norm GRU cell's update (world/gru.h) after its linear part: with z (..., 3 d) and the
// previous state h (..., d), y = layer_norm(z) cut into (r, c, u), r = sigmoid(r),
// c = tanh(r * c), u = sigmoid(u - 1), h' = u * c + (1 - u) * h. The fused choice runs it as one
// kernel each way that saves only z and h for the backward and recomputes the gates there (a
// dozen ops and their saved tensors per RSSM step otherwise); differentiable in z, w, b and h.
torch::Tensor layer_norm_gru(const torch::Tensor& z, const torch::Tensor& w, const torch::Tensor& b, double eps,
                             const torch::Tensor& h);

}  // namespace hrssm::nn
