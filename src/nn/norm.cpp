// nn/norm.h's ops: the choice between the hand-written CPU kernels (nn/cpu/norm_kernel.h) and
// LibTorch's, and the autograd nodes that call the kernels.
#include "nn/norm.h"

#include <atomic>
#include <vector>

#include "common/error.h"
#include "nn/cpu/norm_kernel.h"

namespace hrssm::nn {
namespace {

std::atomic<CpuNorm>& choice() {
  static std::atomic<CpuNorm> c{CpuNorm::kFused};
  return c;
}

// (m, n) contiguous rows -> the same; saves the input, weight, bias and the row statistics.
struct FusedLayerNorm : public torch::autograd::Function<FusedLayerNorm> {
  static torch::Tensor forward(torch::autograd::AutogradContext* ctx, const torch::Tensor& x2d,
                               const torch::Tensor& w, const torch::Tensor& b, bool silu, double eps) {
    const torch::Tensor g = w.contiguous(), bb = b.contiguous();
    torch::Tensor y = torch::empty_like(x2d);
    torch::Tensor mean = torch::empty({x2d.size(0)}, x2d.options());
    torch::Tensor rstd = torch::empty({x2d.size(0)}, x2d.options());
    cpu::layer_norm_forward(x2d, g, bb, y, mean.data_ptr<float>(), rstd.data_ptr<float>(), silu, eps);
    ctx->save_for_backward({x2d, g, bb, mean, rstd});
    ctx->saved_data["silu"] = silu;
    return y;
  }

  static torch::autograd::variable_list backward(torch::autograd::AutogradContext* ctx,
                                                 torch::autograd::variable_list grads) {
    const auto saved = ctx->get_saved_variables();
    const torch::Tensor dout = grads[0].contiguous();
    torch::Tensor dx, dg, db;
    if (ctx->needs_input_grad(0)) dx = torch::empty_like(saved[0]);
    const bool wgrad = ctx->needs_input_grad(1) || ctx->needs_input_grad(2);
    cpu::layer_norm_backward(saved[0], dout, saved[1], saved[2], saved[3], saved[4], dx, wgrad, dg, db,
                             ctx->saved_data["silu"].toBool());
    if (!ctx->needs_input_grad(1)) dg = torch::Tensor();
    if (!ctx->needs_input_grad(2)) db = torch::Tensor();
    return {dx, dg, db, torch::Tensor(), torch::Tensor()};
  }
};

// (m, 3 d) rows z and (m, d) rows h, both contiguous -> (m, d). Saves z, h, the weight, bias and
// the row statistics: the gates are recomputed in the backward, not kept (LibTorch's ops keep
// the normalised row and four d-wide gate tensors per step).
struct FusedNormGru : public torch::autograd::Function<FusedNormGru> {
  static torch::Tensor forward(torch::autograd::AutogradContext* ctx, const torch::Tensor& z2d, const torch::Tensor& w,
                               const torch::Tensor& b, const torch::Tensor& h2d, double eps) {
    const torch::Tensor g = w.contiguous(), bb = b.contiguous();
    const int64_t m = z2d.size(0), d = h2d.size(1);
    torch::Tensor out = torch::empty({m, d}, z2d.options());
    torch::Tensor mean = torch::empty({m}, z2d.options());
    torch::Tensor rstd = torch::empty({m}, z2d.options());
    cpu::layer_norm_gru_forward(z2d, g, bb, h2d, out, mean.data_ptr<float>(), rstd.data_ptr<float>(), eps);
    ctx->save_for_backward({z2d, g, bb, h2d, mean, rstd});
    return out;
  }

  static torch::autograd::variable_list backward(torch::autograd::AutogradContext* ctx,
                                                 torch::autograd::variable_list grads) {
    const auto saved = ctx->get_saved_variables();
    const torch::Tensor &z2d = saved[0], &h2d = saved[3];
    const torch::Tensor dout = grads[0].contiguous();
    torch::Tensor dz, dg, db, dh;
    if (ctx->needs_input_grad(0)) dz = torch::empty_like(z2d);
    if (ctx->needs_input_grad(3)) dh = torch::empty_like(h2d);
    const bool wgrad = ctx->needs_input_grad(1) || ctx->needs_input_grad(2);
    cpu::layer_norm_gru_backward(z2d, saved[1], saved[2], h2d, dout, saved[4], saved[5], dz, dh, wgrad, dg, db);
    if (!ctx->needs_input_grad(1)) dg = torch::Tensor();
    if (!ctx->needs_input_grad(2)) db = torch::Tensor();
    return {dz, dg, db, dh, torch::Tensor()};
  }
};

bool is_cpu_float(const torch::Tensor& t) { return t.defined() && t.is_cpu() && t.scalar_type() == torch::kFloat; }

bool takes_fused(const torch::Tensor& x, const torch::Tensor& w, const torch::Tensor& b) {
  if (choice().load(std::memory_order_relaxed) != CpuNorm::kFused) return false;
  if (!is_cpu_float(x) || !is_cpu_float(w) || !is_cpu_float(b)) return false;
  if (x.dim() < 1 || x.numel() == 0 || x.is_sparse() || x.is_mkldnn()) return false;
  const int64_t n = x.size(-1);
  return w.dim() == 1 && b.dim() == 1 && w.size(0) == n && b.size(0) == n;
}

torch::Tensor norm(const torch::Tensor& x, const torch::Tensor& w, const torch::Tensor& b, double eps, bool silu) {
  if (!takes_fused(x, w, b)) {
    const torch::Tensor y = torch::layer_norm(x, {x.size(-1)}, w, b, eps);
    return silu ? torch::silu(y) : y;
  }
  const int64_t n = x.size(-1);
  // A copy only when the rows are not contiguous already (LibTorch's layer_norm makes the same one).
  const torch::Tensor x2d = x.reshape({-1, n}).contiguous();
  torch::Tensor y;
  if (torch::GradMode::is_enabled() && (x.requires_grad() || w.requires_grad() || b.requires_grad())) {
    y = FusedLayerNorm::apply(x2d, w, b, silu, eps);
  } else {  // acting, targets, no_grad passes: no autograd node, no row statistics kept
    y = torch::empty_like(x2d);
    cpu::layer_norm_forward(x2d, w.contiguous(), b.contiguous(), y, nullptr, nullptr, silu, eps);
  }
  return y.view(x.sizes());
}

}  // namespace

CpuNorm parse_cpu_norm(const std::string& name) {
  if (name == "auto" || name == "fused") return CpuNorm::kFused;
  if (name == "plain") return CpuNorm::kPlain;
  throw UsageError("cpu_norm must be auto, fused or plain, got '" + name + "'");
}

const char* cpu_norm_name(CpuNorm m) { return m == CpuNorm::kFused ? "fused" : "plain"; }

void set_cpu_norm(CpuNorm m) { choice().store(m); }

CpuNorm cpu_norm() { return choice().load(); }

torch::Tensor layer_norm(const torch::Tensor& x, const torch::Tensor& w, const torch::Tensor& b, double eps) {
  return norm(x, w, b, eps, /*silu=*/false);
}

torch::Tensor layer_norm_silu(const torch::Tensor& x, const torch::Tensor& w, const torch::Tensor& b, double eps) {
  return norm(x, w, b, eps, /*silu=*/true);
}

torch::Tensor layer_norm_gru(const torch::Tensor& z, const torch::Tensor& w, const torch::Tensor& b, double eps,
                             const torch::Tensor& h) {
  const int64_t d = h.size(-1);
  const bool same_rows = z.dim() == h.dim() && z.sizes().slice(0, z.dim() - 1) == h.sizes().slice(0, h.dim() - 1);
  if (!takes_fused(z, w, b) || !is_cpu_float(h) || !same_rows || z.size(-1) != 3 * d || d == 0) {
    // LibTorch's ops, the formula of world/gru.h.
    const auto parts = torch::layer_norm(z, {z.size(-1)}, w, b, eps).chunk(3, -1);
    const torch::Tensor reset = torch::sigmoid(parts[0]);
    const torch::Tensor cand = torch::tanh(reset * parts[1]);
    const torch::Tensor update = torch::sigmoid(parts[2] - 1.0);
    return update * cand + (1.0 - update) * h;
  }
  const torch::Tensor z2d = z.reshape({-1, 3 * d}).contiguous();
  const torch::Tensor h2d = h.reshape({-1, d}).contiguous();  // the initial state is an expanded row
  torch::Tensor out;
  if (torch::GradMode::is_enabled() &&
      (z.requires_grad() || w.requires_grad() || b.requires_grad() || h.requires_grad())) {
    out = FusedNormGru::apply(z2d, w, b, h2d, eps);
  } else {
    out = torch::empty({z2d.size(0), d}, z2d.options());
    cpu::layer_norm_gru_forward(z2d, w.contiguous(), b.contiguous(), h2d, out, nullptr, nullptr, eps);
  }
  std::vector<int64_t> shape(h.sizes().begin(), h.sizes().end());
  return out.view(shape);
}

}  // namespace hrssm::nn
