// Branch-free float math for the CPU kernels (nn/cpu/norm_kernel.cpp): exp, sigmoid and tanh
// written so that the loops calling them vectorise, and a fixed-order total of partial sums.
// Always inlined, so each caller's instruction set (its target_clones variant) applies.
#pragma once

#include <cmath>
#include <cstdint>
#include <cstring>

#if defined(__GNUC__)
#define HRSSM_CPU_INLINE inline __attribute__((always_inline))
#define HRSSM_CPU_LAMBDA_INLINE __attribute__((always_inline))
#else
#define HRSSM_CPU_INLINE inline
#define HRSSM_CPU_LAMBDA_INLINE
#endif

namespace hrssm::nn::cpu {

// Row reductions keep this many partial sums. A float sum into one accumulator is not vectorised
// (that would reorder it, which the compiler may not do without -ffast-math); independent lanes
// are, and the 16 partials are added in a fixed order at the end, so a row's result does not
// depend on the thread or the chunk it ran in.
constexpr int kLanes = 16;

// The lanes' total as a tree of halves (a fixed order): four dependent additions, where a running
// sum is sixteen, which at 16-channel rows is most of a row's latency.
HRSSM_CPU_INLINE float lane_total(const float* acc) {
  float t[kLanes];
  for (int l = 0; l < kLanes; ++l) t[l] = acc[l];
  for (int half = kLanes / 2; half > 0; half /= 2)
    for (int l = 0; l < half; ++l) t[l] += t[l + half];
  return t[0];
}

HRSSM_CPU_INLINE float float_from_bits(int32_t i) {
  float f;
  std::memcpy(&f, &i, sizeof f);
  return f;
}

// x, or c where `beyond` holds, as arithmetic rather than a select. With `x < c ? c : x` GCC
// threads the constant branch through the rest of exp_f and the caller, and the vectorised loop
// then evaluates that branch for every element too: z / (1 + exp(88)) is a denormal for every
// ordinary z, and denormal results cost a microcode assist each (several times the SiLU's own
// time). NaN stays NaN (NaN * 0 is NaN); an infinite x becomes NaN as well.
HRSSM_CPU_INLINE float clamp_to(float x, float c, bool beyond) {
  // (A bool-to-float conversion does not vectorise; a select between two constants does.)
  const float m = beyond ? 1.0f : 0.0f;
  return c * m + x * (1.0f - m);
}

// exp(x), branch-free so that the loops calling it vectorise (glibc's expf is a call per element,
// and its vector variant needs -ffast-math). Cephes' expf: x = n ln2 + r with |r| <= ln2/2 (ln2 in
// two parts, so r is exact), a degree-6 polynomial for exp(r), 2^n built in the exponent bits;
// relative error ~2 ulp. The input is clamped to where 2^n stays a normal float: exp(-87) is
// 1.6e-38 instead of a denormal or 0, exp(88) 1.65e38 instead of inf, so silu(z) for z < -88 is
// z * 6e-39 instead of ~0, and its gradient likewise.
HRSSM_CPU_INLINE float exp_f(float x) {
  x = clamp_to(x, -87.0f, x < -87.0f);
  x = clamp_to(x, 88.0f, x > 88.0f);
  // Round x log2(e) to the nearest integer: adding and subtracting 1.5 * 2^23 drops the fraction
  // (the default round-to-nearest mode), which vectorises where nearbyint() need not.
  const float n = (x * 1.44269504088896341f + 12582912.0f) - 12582912.0f;
  float r = x - n * 0.693359375f;
  r = r - n * -2.12194440e-4f;
  float p = 1.9875691500e-4f;
  p = p * r + 1.3981999507e-3f;
  p = p * r + 8.3334519073e-3f;
  p = p * r + 4.1665795894e-2f;
  p = p * r + 1.6666665459e-1f;
  p = p * r + 5.0000001201e-1f;
  p = p * r * r + r + 1.0f;
  return p * float_from_bits((static_cast<int32_t>(n) + 127) << 23);
}

HRSSM_CPU_INLINE float sigmoid_f(float z) { return 1.0f / (1.0f + exp_f(-z)); }

// tanh(x), branch-free as exp_f. Cephes' tanhf split: an odd polynomial below |x| = 0.625 (where
// 1 - 2 / (e^2|x| + 1) would lose digits to cancellation), that form above; both are computed and
// one is picked by arithmetic (clamp_to's reason). Relative error a few ulp against LibTorch's 1.
HRSSM_CPU_INLINE float tanh_f(float x) {
  const float ax = std::fabs(x);
  const float big = 1.0f - 2.0f / (exp_f(2.0f * ax) + 1.0f);
  const float z = x * x;
  float p = -5.70498872745e-3f;
  p = p * z + 2.06390887954e-2f;
  p = p * z - 5.37397155531e-2f;
  p = p * z + 1.33314422036e-1f;
  p = p * z - 3.33332819422e-1f;
  const float small = p * z * ax + ax;
  const float m = ax < 0.625f ? 1.0f : 0.0f;
  return std::copysign(small * m + big * (1.0f - m), x);
}

}  // namespace hrssm::nn::cpu
