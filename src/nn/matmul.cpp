#include "nn/matmul.h"

#include <atomic>

#include "common/error.h"

#ifdef HRSSM_HAVE_DNNL
#include <dnnl.h>
#endif

namespace hrssm::nn {
namespace {

CpuMatmul auto_choice() { return dnnl_available() ? CpuMatmul::kDnnl : CpuMatmul::kBlas; }

std::atomic<CpuMatmul>& choice() {
  static std::atomic<CpuMatmul> c{auto_choice()};
  return c;
}

#ifdef HRSSM_HAVE_DNNL

// C (m x n, leading dimension ldc) = op(A) @ op(B) + beta C, row-major, as dnnl_sgemm computes it.
void sgemm(char ta, char tb, int64_t m, int64_t n, int64_t k, const float* a, int64_t lda, const float* b,
           int64_t ldb, float beta, float* c, int64_t ldc) {
  const dnnl_status_t st = dnnl_sgemm(ta, tb, m, n, k, 1.0f, a, lda, b, ldb, beta, c, ldc);
  TORCH_CHECK(st == dnnl_success, "dnnl_sgemm failed with status ", static_cast<int>(st));
}

// w with unit stride along its rows and a row stride of at least a row (the layout dnnl_sgemm
// reads; a column block of a wider matrix keeps its row stride), copied only when it is not.
torch::Tensor row_major(const torch::Tensor& w) {
  if (w.stride(1) == 1 && w.stride(0) >= w.size(1)) return w;
  // Not contiguous(): a tensor with one row counts as contiguous whatever its row stride.
  return torch::empty(w.sizes(), w.options()).copy_(w);
}

// y = x @ w^T + b on (M, in) rows. The backward computes only the gradients that are needed;
// it is not itself differentiable (no double backward).
struct DnnlLinear : public torch::autograd::Function<DnnlLinear> {
  static torch::Tensor forward(torch::autograd::AutogradContext* ctx, const torch::Tensor& x2d,
                               const torch::Tensor& w_in, const c10::optional<torch::Tensor>& b) {
    const torch::Tensor w = row_major(w_in);
    const int64_t m = x2d.size(0), k = x2d.size(1), n = w.size(0);
    const bool bias = b.has_value() && b->defined();
    // With a bias, C starts as the bias rows and the product is added to it (beta 1), as addmm does.
    torch::Tensor y = bias ? b->expand({m, n}).contiguous() : torch::empty({m, n}, x2d.options());
    sgemm('N', 'T', m, n, k, x2d.data_ptr<float>(), k, w.data_ptr<float>(), w.stride(0), bias ? 1.0f : 0.0f,
          y.data_ptr<float>(), n);
    // The input only for the weight's gradient: a frozen weight (the world model and critic in the
    // actor's imagination, agent/actor_critic.cpp) needs just itself for dx, and its input would
    // otherwise live as long as the graph.
    ctx->save_for_backward({w_in.requires_grad() ? x2d : torch::Tensor(), w_in});
    ctx->saved_data["bias"] = bias;
    ctx->saved_data["rows"] = m;
    return y;
  }

  static torch::autograd::variable_list backward(torch::autograd::AutogradContext* ctx,
                                                 torch::autograd::variable_list grads) {
    const auto saved = ctx->get_saved_variables();
    const torch::Tensor& x = saved[0];
    const torch::Tensor w = row_major(saved[1]);
    const torch::Tensor dy = grads[0].contiguous();
    const int64_t m = ctx->saved_data["rows"].toInt(), k = w.size(1), n = w.size(0);
    torch::Tensor dx, dw, db;
    if (ctx->needs_input_grad(0)) {  // dx = dy @ w
      dx = torch::empty({m, k}, dy.options());
      sgemm('N', 'N', m, k, n, dy.data_ptr<float>(), n, w.data_ptr<float>(), w.stride(0), 0.0f, dx.data_ptr<float>(), k);
    }
    if (ctx->needs_input_grad(1)) {  // dw = dy^T @ x (x was saved: the weight required a gradient)
      dw = torch::empty({n, k}, dy.options());
      sgemm('T', 'N', n, k, m, dy.data_ptr<float>(), n, x.data_ptr<float>(), k, 0.0f, dw.data_ptr<float>(), k);
    }
    if (ctx->saved_data["bias"].toBool() && ctx->needs_input_grad(2)) db = dy.sum(0);
    return {dx, dw, db};
  }
};

bool takes_dnnl(const torch::Tensor& x, const torch::Tensor& w, const torch::Tensor& b) {
  if (choice().load(std::memory_order_relaxed) != CpuMatmul::kDnnl) return false;
  if (!x.is_cpu() || !w.is_cpu() || x.scalar_type() != torch::kFloat || w.scalar_type() != torch::kFloat) return false;
  if (b.defined() && (!b.is_cpu() || b.scalar_type() != torch::kFloat)) return false;
  return x.dim() >= 1 && x.numel() > 0 && w.size(0) > 0 && w.size(1) > 0;
}

#endif  // HRSSM_HAVE_DNNL

}  // namespace

bool dnnl_available() {
#ifdef HRSSM_HAVE_DNNL
  return true;
#else
  return false;
#endif
}

CpuMatmul parse_cpu_matmul(const std::string& name) {
  if (name == "auto") return auto_choice();
  if (name == "blas") return CpuMatmul::kBlas;
  if (name == "dnnl") {
    if (!dnnl_available())
      throw UsageError("cpu_matmul: dnnl: this build has no oneDNN (install libdnnl-dev and rebuild), use blas or auto");
    return CpuMatmul::kDnnl;
  }
  throw UsageError("cpu_matmul must be auto, dnnl or blas, got '" + name + "'");
}

const char* cpu_matmul_name(CpuMatmul m) { return m == CpuMatmul::kDnnl ? "dnnl" : "blas"; }

void set_cpu_matmul(CpuMatmul m) {
  if (m == CpuMatmul::kDnnl && !dnnl_available()) throw UsageError("cpu_matmul: this build has no oneDNN");
  choice().store(m);
}

CpuMatmul cpu_matmul() { return choice().load(); }

torch::Tensor linear_wt(const torch::Tensor& x, const torch::Tensor& w, const torch::Tensor& b) {
#ifdef HRSSM_HAVE_DNNL
  if (takes_dnnl(x, w, b)) {
    std::vector<int64_t> shape(x.sizes().begin(), x.sizes().end());
    const torch::Tensor x2d = x.reshape({-1, x.size(-1)}).contiguous();
    torch::Tensor y = DnnlLinear::apply(x2d, w, b.defined() ? c10::optional<torch::Tensor>(b) : c10::nullopt);
    shape.back() = w.size(0);
    return y.view(shape);
  }
#endif
  return torch::linear(x, w, b);
}

}  // namespace hrssm::nn
