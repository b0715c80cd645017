#include "nn/cpu/norm_kernel.h"

#include <ATen/Parallel.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "nn/cpu/fast_math.h"

// at::parallel_for of an OpenMP build of LibTorch is inline code around `#pragma omp parallel`:
// compiled without OpenMP it runs every kernel below on one thread (CMakeLists.txt compiles this
// file with OpenMP).
#if AT_PARALLEL_OPENMP && !defined(_OPENMP)
#warning "nn/cpu/norm_kernel.cpp compiled without OpenMP: its kernels run on one thread"
#endif

// The kernels are compiled for three instruction sets and picked at load time by the CPU's
// features (GCC's function multiversioning: an ifunc resolver): SSE2 (every x86-64), AVX2+FMA
// (x86-64-v3) and AVX-512 (x86-64-v4): the SiLU's exp is compute-bound, so each wider vector
// unit makes the forward faster. The row functions are always inlined into each variant, so they take its
// instruction set. Other compilers and targets get the one baseline build.
#if defined(__GNUC__) && !defined(__clang__) && __GNUC__ >= 12 && defined(__x86_64__) && defined(__linux__)
#define HRSSM_CPU_TARGETS __attribute__((target_clones("default", "arch=x86-64-v3", "arch=x86-64-v4")))
#else
#define HRSSM_CPU_TARGETS
#endif

namespace hrssm::nn::cpu {
namespace {

// Elements per parallel task: below this, splitting costs more than it saves (LibTorch's own
// grain for elementwise ops is 32768).
constexpr int64_t kGrainElems = 16384;
// The weight and bias gradients sum over every row: in float over this many rows of a chunk, then
// into a double per column, so a 1M-row sum (the encoder's first LayerNorm at 16x64) keeps float
// rounding of a 64-term sum rather than of a 500k-term one.
constexpr int64_t kFlushRows = 64;

// One row of y = (silu of) z, z = (x * rstd + shift) * g + b: LibTorch's form, with
// silu(z) = z / (1 + exp(-z)) as its kernel computes it. (A function of its own: GCC keeps
// __restrict on parameters, not reliably on pointers declared in a loop.)
template <int64_t kN, bool kSilu>
HRSSM_CPU_INLINE void affine_row(const float* __restrict x, const float* __restrict g, const float* __restrict b,
                                 float* __restrict y, int64_t n_rt, float rstd, float shift) {
  const int64_t n = kN > 0 ? kN : n_rt;
  for (int64_t k = 0; k < n; ++k) {
    const float z = (x[k] * rstd + shift) * g[k] + b[k];
    y[k] = kSilu ? z / (1.0f + exp_f(-z)) : z;
  }
}

// One row's mean and rstd. As LibTorch: mean and (biased) variance in float,
// rstd = 1 / sqrt(var + eps). The variance is a second pass over the row in cache (the sum of
// squared deviations), not a running update.
template <int64_t kN>
HRSSM_CPU_INLINE void row_stats(const float* __restrict xr, int64_t n_rt, float eps, float* mean_out,
                                float* rstd_out) {
  const int64_t n = kN > 0 ? kN : n_rt;
  const float inv_n = 1.0f / static_cast<float>(n);
  float acc[kLanes] = {};
  int64_t j = 0;
  for (; j + kLanes <= n; j += kLanes)
    for (int l = 0; l < kLanes; ++l) acc[l] += xr[j + l];
  for (int l = 0; j + l < n; ++l) acc[l] += xr[j + l];
  const float mean = lane_total(acc) * inv_n;
  float sq[kLanes] = {};
  j = 0;
  for (; j + kLanes <= n; j += kLanes)
    for (int l = 0; l < kLanes; ++l) {
      const float d = xr[j + l] - mean;
      sq[l] += d * d;
    }
  for (int l = 0; j + l < n; ++l) {
    const float d = xr[j + l] - mean;
    sq[l] += d * d;
  }
  *mean_out = mean;
  *rstd_out = 1.0f / std::sqrt(lane_total(sq) * inv_n + eps);
}

// Rows [r0, r1) of y = (silu of) (x - mean) * rstd * g + b; mean and rstd per row when wanted.
template <int64_t kN, bool kSilu>
HRSSM_CPU_INLINE void forward_rows(const float* __restrict x, const float* __restrict g, const float* __restrict b,
                                   float* __restrict y, float* __restrict mean_out, float* __restrict rstd_out,
                                   int64_t n_rt, float eps, int64_t r0, int64_t r1) {
  const int64_t n = kN > 0 ? kN : n_rt;
  for (int64_t i = r0; i < r1; ++i) {
    const float* __restrict xr = x + i * n;
    float* __restrict yr = y + i * n;
    float mean, rstd;
    row_stats<kN>(xr, n, eps, &mean, &rstd);
    affine_row<kN, kSilu>(xr, g, b, yr, n, rstd, -mean * rstd);
    if (mean_out != nullptr) {
      mean_out[i] = mean;
      rstd_out[i] = rstd;
    }
  }
}

// Scratch of one backward chunk: the weight/bias gradient partials of the last rows (float) and
// the SiLU-scaled output gradient of the current row.
struct BackwardScratch {
  std::vector<float> dg, db, dz;
  explicit BackwardScratch(int64_t n) : dg(n, 0.0f), db(n, 0.0f), dz(n) {}
};

// One row of the SiLU's gradient: dz = dout * silu'(z), silu'(z) = s (1 + z (1 - s)),
// s = sigmoid(z), z recomputed from x (the forward saved neither z nor s).
template <int64_t kN>
HRSSM_CPU_INLINE void silu_grad_row(const float* __restrict x, const float* __restrict dout, const float* __restrict g,
                                    const float* __restrict b, float* __restrict dz, int64_t n_rt, float m, float r) {
  const int64_t n = kN > 0 ? kN : n_rt;
  for (int64_t k = 0; k < n; ++k) {
    const float z = (x[k] - m) * r * g[k] + b[k];
    const float sg = sigmoid_f(z);
    dz[k] = dout[k] * (sg * (1.0f + z * (1.0f - sg)));
  }
}

// One row's sums of dz g and dz g xh (into *sum_g, *sum_gx) and, with kWGrad, its terms of the
// weight and bias gradients (dz xh and dz, added to pdg and pdb).
template <int64_t kN, bool kWGrad>
HRSSM_CPU_INLINE void reduce_row(const float* __restrict x, const float* __restrict dz, const float* __restrict g,
                                 float* __restrict pdg, float* __restrict pdb, int64_t n_rt, float m, float r,
                                 float* sum_g, float* sum_gx) {
  const int64_t n = kN > 0 ? kN : n_rt;
  float ag[kLanes] = {}, agx[kLanes] = {};
  auto term = [&](int64_t k, int l) HRSSM_CPU_LAMBDA_INLINE {
    const float xh = (x[k] - m) * r;
    const float gd = dz[k] * g[k];
    ag[l] += gd;
    agx[l] += gd * xh;
    if (kWGrad) {
      pdg[k] += dz[k] * xh;
      pdb[k] += dz[k];
    }
  };
  int64_t j = 0;
  for (; j + kLanes <= n; j += kLanes)
    for (int l = 0; l < kLanes; ++l) term(j + l, l);
  for (int l = 0; j + l < n; ++l) term(j + l, l);
  *sum_g = lane_total(ag);
  *sum_gx = lane_total(agx);
}

// One row of dx = rstd (dz g - mean(dz g) - xh mean(dz g xh)).
template <int64_t kN>
HRSSM_CPU_INLINE void dx_row(const float* __restrict x, const float* __restrict dz, const float* __restrict g,
                             float* __restrict dx, int64_t n_rt, float m, float r, float mg, float mgx) {
  const int64_t n = kN > 0 ? kN : n_rt;
  for (int64_t k = 0; k < n; ++k) {
    const float xh = (x[k] - m) * r;
    dx[k] = r * (dz[k] * g[k] - mg - xh * mgx);
  }
}

// Adds a chunk's float partials of the weight and bias gradients into its double sums and clears
// them.
HRSSM_CPU_INLINE void flush_partials(float* __restrict pdg, float* __restrict pdb, double* __restrict wg,
                                     double* __restrict wb, int64_t n) {
  for (int64_t k = 0; k < n; ++k) {
    wg[k] += pdg[k];
    wb[k] += pdb[k];
    pdg[k] = 0.0f;
    pdb[k] = 0.0f;
  }
}

// Rows [r0, r1) of the backward, for out = silu(z) (or z), z = xh g + b, xh = (x - mean) rstd:
// dz (= dout without the SiLU), dx (when not null), and with kWGrad the weight and bias gradients
// sum(dz xh) and sum(dz) over the rows: in the scratch's float partials, flushed into wg, wb
// (double) every kFlushRows rows.
template <int64_t kN, bool kWGrad, typename RowGrad>
HRSSM_CPU_INLINE void backward_rows_with(const float* x, RowGrad row_grad, const float* g, const float* mean,
                                         const float* rstd, float* dx, double* wg, double* wb, BackwardScratch& s,
                                         int64_t n_rt, int64_t r0, int64_t r1) {
  const int64_t n = kN > 0 ? kN : n_rt;
  const float inv_n = 1.0f / static_cast<float>(n);
  float* pdg = s.dg.data();
  float* pdb = s.db.data();
  auto flush = [&] { flush_partials(pdg, pdb, wg, wb, n); };
  int64_t since_flush = 0;
  for (int64_t i = r0; i < r1; ++i) {
    const float* xr = x + i * n;
    const float m = mean[i], r = rstd[i];
    const float* dz = row_grad(i, xr, m, r);  // the gradient at the norm's output, row i
    float sum_g, sum_gx;
    reduce_row<kN, kWGrad>(xr, dz, g, pdg, pdb, n, m, r, &sum_g, &sum_gx);
    if (dx != nullptr) dx_row<kN>(xr, dz, g, dx + i * n, n, m, r, sum_g * inv_n, sum_gx * inv_n);
    if (kWGrad && ++since_flush == kFlushRows) {
      flush();
      since_flush = 0;
    }
  }
  if (kWGrad) flush();
}

// backward_rows_with for out = silu(z) (or z): dz is dout, through the SiLU's gradient with kSilu.
template <int64_t kN, bool kSilu, bool kWGrad>
HRSSM_CPU_INLINE void backward_rows(const float* x, const float* dout, const float* g, const float* b,
                                    const float* mean, const float* rstd, float* dx, double* wg, double* wb,
                                    BackwardScratch& s, int64_t n_rt, int64_t r0, int64_t r1) {
  const int64_t n = kN > 0 ? kN : n_rt;
  auto row_grad = [&](int64_t i, const float* xr, float m, float r) HRSSM_CPU_LAMBDA_INLINE -> const float* {
    if (!kSilu) return dout + i * n;
    silu_grad_row<kN>(xr, dout + i * n, g, b, s.dz.data(), n, m, r);
    return s.dz.data();
  };
  backward_rows_with<kN, kWGrad>(x, row_grad, g, mean, rstd, dx, wg, wb, s, n_rt, r0, r1);
}

int64_t grain_rows(int64_t n) { return std::max<int64_t>(1, kGrainElems / std::max<int64_t>(1, n)); }

// What a forward or backward pass over rows reads and writes; the row ranges are the threads'.
struct ForwardJob {
  const float *x, *g, *b;
  float *y, *mean, *rstd;  // mean, rstd: null when not kept
  int64_t n;
  float eps;
  bool silu;
};

struct BackwardJob {
  const float *x, *dout, *g, *b, *mean, *rstd;
  float* dx;  // null: no input gradient
  int64_t n;
  bool silu, wgrad;
};

// Compile-time widths for the networks' channel LayerNorms (16..128, where a row is a few vector
// registers and the loops, unrolled fully, lose their per-row overhead); 0 = the width at run time.
template <int64_t kN>
HRSSM_CPU_INLINE void forward_width(const ForwardJob& j, int64_t r0, int64_t r1) {
  if (j.silu)
    forward_rows<kN, true>(j.x, j.g, j.b, j.y, j.mean, j.rstd, j.n, j.eps, r0, r1);
  else
    forward_rows<kN, false>(j.x, j.g, j.b, j.y, j.mean, j.rstd, j.n, j.eps, r0, r1);
}

HRSSM_CPU_TARGETS void forward_range(const ForwardJob& j, int64_t r0, int64_t r1) {
  switch (j.n) {
    case 16: forward_width<16>(j, r0, r1); return;
    case 32: forward_width<32>(j, r0, r1); return;
    case 64: forward_width<64>(j, r0, r1); return;
    case 128: forward_width<128>(j, r0, r1); return;
    default: forward_width<0>(j, r0, r1); return;
  }
}

template <int64_t kN>
HRSSM_CPU_INLINE void backward_width(const BackwardJob& j, double* wg, double* wb, BackwardScratch& s, int64_t r0,
                                     int64_t r1) {
  if (j.silu && j.wgrad)
    backward_rows<kN, true, true>(j.x, j.dout, j.g, j.b, j.mean, j.rstd, j.dx, wg, wb, s, j.n, r0, r1);
  else if (j.silu)
    backward_rows<kN, true, false>(j.x, j.dout, j.g, j.b, j.mean, j.rstd, j.dx, wg, wb, s, j.n, r0, r1);
  else if (j.wgrad)
    backward_rows<kN, false, true>(j.x, j.dout, j.g, j.b, j.mean, j.rstd, j.dx, wg, wb, s, j.n, r0, r1);
  else
    backward_rows<kN, false, false>(j.x, j.dout, j.g, j.b, j.mean, j.rstd, j.dx, wg, wb, s, j.n, r0, r1);
}

HRSSM_CPU_TARGETS void backward_range(const BackwardJob& j, double* wg, double* wb, BackwardScratch& s, int64_t r0,
                                      int64_t r1) {
  switch (j.n) {
    case 16: backward_width<16>(j, wg, wb, s, r0, r1); return;
    case 32: backward_width<32>(j, wg, wb, s, r0, r1); return;
    case 64: backward_width<64>(j, wg, wb, s, r0, r1); return;
    case 128: backward_width<128>(j, wg, wb, s, r0, r1); return;
    default: backward_width<0>(j, wg, wb, s, r0, r1); return;
  }
}

// The rows are cut into at most one chunk per thread (and at least grain_rows(n) rows each).
int64_t chunk_count(int64_t m, int64_t n) {
  return std::max<int64_t>(1, std::min<int64_t>(at::get_num_threads(), (m + grain_rows(n) - 1) / grain_rows(n)));
}

// dg, db (n floats each) = the sums over the chunks, in chunk order, of each chunk's weight and
// bias gradient in acc (2 n doubles per chunk: weight, then bias).
void add_chunk_sums(const std::vector<double>& acc, int64_t chunks, int64_t n, const torch::TensorOptions& options,
                    torch::Tensor& dg, torch::Tensor& db) {
  dg = torch::empty({n}, options);
  db = torch::empty({n}, options);
  float* dgp = dg.data_ptr<float>();
  float* dbp = db.data_ptr<float>();
  for (int64_t k = 0; k < n; ++k) {
    double sg = 0.0, sb = 0.0;
    for (int64_t c = 0; c < chunks; ++c) {
      sg += acc[c * 2 * n + k];
      sb += acc[c * 2 * n + n + k];
    }
    dgp[k] = static_cast<float>(sg);
    dbp[k] = static_cast<float>(sb);
  }
}

// The backward's reduction over rows: the m rows (n wide) are cut into at most one chunk per
// thread, range(wg, wb, scratch, r0, r1) runs each chunk with its own scratch and its own double
// weight/bias sums (null without wgrad), and dg, db are the chunks' sums added in chunk order at
// the end (no atomics; the same result for the same thread count).
template <typename Range>
void reduce_over_chunks(int64_t m, int64_t n, bool wgrad, const torch::TensorOptions& options, torch::Tensor& dg,
                        torch::Tensor& db, Range range) {
  const int64_t chunks = chunk_count(m, n);
  std::vector<double> acc(wgrad ? static_cast<size_t>(chunks * 2 * n) : 0, 0.0);
  at::parallel_for(0, chunks, 1, [&](int64_t c0, int64_t c1) {
    for (int64_t c = c0; c < c1; ++c) {
      BackwardScratch s(n);
      double* wg = wgrad ? acc.data() + c * 2 * n : nullptr;
      range(wg, wgrad ? wg + n : nullptr, s, m * c / chunks, m * (c + 1) / chunks);
    }
  });
  if (wgrad) add_chunk_sums(acc, chunks, n, options, dg, db);
}

// ---- LayerNorm + the GRU's gates (layer_norm_gru) ----
// z rows are 3 d wide: the normalised row y = (z * rstd + shift) g + b is cut into (r, c, u) of d
// each, and the output row is d wide.

// Unit k's gates: r = sigmoid(y_r), c = tanh(r y_c), u = sigmoid(y_u - 1) (and y_c), the same
// arithmetic in the forward and in the backward's recomputation.
struct GruGates {
  float yc, r, c, u;
};

HRSSM_CPU_INLINE GruGates gru_gates(const float* __restrict z, const float* __restrict g, const float* __restrict b,
                                    int64_t d, int64_t k, float rstd, float shift) {
  const float yr = (z[k] * rstd + shift) * g[k] + b[k];
  const float yc = (z[d + k] * rstd + shift) * g[d + k] + b[d + k];
  const float yu = (z[2 * d + k] * rstd + shift) * g[2 * d + k] + b[2 * d + k];
  const float r = sigmoid_f(yr);
  return {yc, r, tanh_f(r * yc), sigmoid_f(yu - 1.0f)};
}

// One row of h' = u c + (1 - u) h.
HRSSM_CPU_INLINE void gru_forward_row(const float* __restrict z, const float* __restrict g, const float* __restrict b,
                                      const float* __restrict h, float* __restrict out, int64_t d, float rstd,
                                      float shift) {
  for (int64_t k = 0; k < d; ++k) {
    const GruGates q = gru_gates(z, g, b, d, k, rstd, shift);
    out[k] = q.u * q.c + (1.0f - q.u) * h[k];
  }
}

// One row of the gates' backward: dy (3 d, the gradient at the normalised row) and, with kDh, dh
// (d) from dout, the gates recomputed exactly as the forward computed them. Written so that GCC
// vectorises its loop, which it did not as plain inline code: a null test of dh in the loop ("control
// flow in loop") became the template argument kDh, and inlined into backward_rows_with's row loop
// (through the row_grad lambda) the loop stayed scalar even so, so it is a function of its own,
// cloned per ISA level as the range functions are (the scalar loop took over ten times the
// forward's time).
template <bool kDh>
HRSSM_CPU_TARGETS __attribute__((noinline)) void gru_grad_row(const float* __restrict z, const float* __restrict dout,
                                                              const float* __restrict g, const float* __restrict b,
                                                              const float* __restrict h, float* __restrict dy,
                                                              float* __restrict dh, int64_t d, float rstd,
                                                              float shift) {
  for (int64_t k = 0; k < d; ++k) {
    const auto [yc, r, c, u] = gru_gates(z, g, b, d, k, rstd, shift);
    const float go = dout[k];
    const float dt = go * u * (1.0f - c * c);  // at the tanh's input r y_c
    dy[k] = dt * yc * (r * (1.0f - r));
    dy[d + k] = dt * r;
    dy[2 * d + k] = go * (c - h[k]) * (u * (1.0f - u));
    if constexpr (kDh) dh[k] = go * (1.0f - u);
  }
}

struct GruJob {
  const float *z, *g, *b, *h, *dout, *mean, *rstd;
  float *out, *dz, *dh;  // the forward writes out; the backward dz and dh (null: not wanted)
  int64_t d;
  float eps;
};

HRSSM_CPU_TARGETS void gru_forward_range(const GruJob& j, float* mean, float* rstd, int64_t r0, int64_t r1) {
  const int64_t d = j.d, n = 3 * d;
  for (int64_t i = r0; i < r1; ++i) {
    float m, r;
    row_stats<0>(j.z + i * n, n, j.eps, &m, &r);
    gru_forward_row(j.z + i * n, j.g, j.b, j.h + i * d, j.out + i * d, d, r, -m * r);
    if (mean != nullptr) {
      mean[i] = m;
      rstd[i] = r;
    }
  }
}

// Rows [r0, r1) of the backward: dz (when not null), dh (when not null), and with wgrad the
// weight and bias gradients, by backward_rows_with with the gates' gradient as the row gradient.
HRSSM_CPU_TARGETS void gru_backward_range(const GruJob& j, bool wgrad, double* wg, double* wb, BackwardScratch& s,
                                          int64_t r0, int64_t r1) {
  const int64_t d = j.d, n = 3 * d;
  auto row_grad = [&](int64_t i, const float* zr, float m, float r) HRSSM_CPU_LAMBDA_INLINE -> const float* {
    if (j.dh != nullptr)
      gru_grad_row<true>(zr, j.dout + i * d, j.g, j.b, j.h + i * d, s.dz.data(), j.dh + i * d, d, r, -m * r);
    else
      gru_grad_row<false>(zr, j.dout + i * d, j.g, j.b, j.h + i * d, s.dz.data(), nullptr, d, r, -m * r);
    return s.dz.data();
  };
  if (wgrad)
    backward_rows_with<0, true>(j.z, row_grad, j.g, j.mean, j.rstd, j.dz, wg, wb, s, n, r0, r1);
  else
    backward_rows_with<0, false>(j.z, row_grad, j.g, j.mean, j.rstd, j.dz, wg, wb, s, n, r0, r1);
}

}  // namespace

void layer_norm_forward(const torch::Tensor& x, const torch::Tensor& g, const torch::Tensor& b, torch::Tensor& y,
                        float* mean, float* rstd, bool silu, double eps) {
  const int64_t m = x.size(0), n = x.size(1);
  const ForwardJob job{x.data_ptr<float>(), g.data_ptr<float>(), b.data_ptr<float>(), y.data_ptr<float>(), mean, rstd,
                       n, static_cast<float>(eps), silu};
  at::parallel_for(0, m, grain_rows(n), [&](int64_t r0, int64_t r1) { forward_range(job, r0, r1); });
}

void layer_norm_backward(const torch::Tensor& x, const torch::Tensor& dout, const torch::Tensor& g,
                         const torch::Tensor& b, const torch::Tensor& mean, const torch::Tensor& rstd,
                         torch::Tensor& dx, bool wgrad, torch::Tensor& dg, torch::Tensor& db, bool silu) {
  const int64_t m = x.size(0), n = x.size(1);
  const BackwardJob job{x.data_ptr<float>(),    dout.data_ptr<float>(), g.data_ptr<float>(),
                        b.data_ptr<float>(),    mean.data_ptr<float>(), rstd.data_ptr<float>(),
                        dx.defined() ? dx.data_ptr<float>() : nullptr, n, silu, wgrad};
  reduce_over_chunks(m, n, wgrad, g.options(), dg, db,
                     [&](double* wg, double* wb, BackwardScratch& s, int64_t r0, int64_t r1) {
                       backward_range(job, wg, wb, s, r0, r1);
                     });
}

void layer_norm_gru_forward(const torch::Tensor& z, const torch::Tensor& g, const torch::Tensor& b,
                            const torch::Tensor& h, torch::Tensor& out, float* mean, float* rstd, double eps) {
  const int64_t m = z.size(0), d = h.size(1);
  const GruJob job{z.data_ptr<float>(), g.data_ptr<float>(), b.data_ptr<float>(), h.data_ptr<float>(),
                   nullptr, nullptr, nullptr, out.data_ptr<float>(), nullptr, nullptr, d, static_cast<float>(eps)};
  at::parallel_for(0, m, grain_rows(3 * d), [&](int64_t r0, int64_t r1) { gru_forward_range(job, mean, rstd, r0, r1); });
}

void layer_norm_gru_backward(const torch::Tensor& z, const torch::Tensor& g, const torch::Tensor& b,
                             const torch::Tensor& h, const torch::Tensor& dout, const torch::Tensor& mean,
                             const torch::Tensor& rstd, torch::Tensor& dz, torch::Tensor& dh, bool wgrad,
                             torch::Tensor& dg, torch::Tensor& db) {
  const int64_t m = z.size(0), d = h.size(1), n = 3 * d;
  const GruJob job{z.data_ptr<float>(), g.data_ptr<float>(), b.data_ptr<float>(), h.data_ptr<float>(),
                   dout.data_ptr<float>(), mean.data_ptr<float>(), rstd.data_ptr<float>(), nullptr,
                   dz.defined() ? dz.data_ptr<float>() : nullptr, dh.defined() ? dh.data_ptr<float>() : nullptr, d,
                   0.0f};
  reduce_over_chunks(m, n, wgrad, g.options(), dg, db,
                     [&](double* wg, double* wb, BackwardScratch& s, int64_t r0, int64_t r1) {
                       gru_backward_range(job, wgrad, wg, wb, s, r0, r1);
                     });
}

}  // namespace hrssm::nn::cpu
