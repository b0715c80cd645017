#include "nn/matmul.h"

#include <algorithm>
#include <atomic>
#include <map>
#include <mutex>
#include <tuple>
#include <vector>

#include "common/error.h"
#include "nn/bf16_product.h"

#ifdef HRSSM_HAVE_DNNL
#include <dnnl.h>
#include <dnnl.hpp>
#endif

namespace hrssm::nn {
namespace {

CpuMatmul auto_choice() { return dnnl_available() ? CpuMatmul::kDnnl : CpuMatmul::kBlas; }

std::atomic<CpuMatmul>& choice() {
  static std::atomic<CpuMatmul> c{auto_choice()};
  return c;
}

std::atomic<bool> flop_counting{false};
std::atomic<int64_t> flops{0};

void count_flops(int64_t n) {
  if (flop_counting.load(std::memory_order_relaxed)) flops.fetch_add(n, std::memory_order_relaxed);
}

thread_local bool bf16_products = false;  // CpuBf16Products

#ifdef HRSSM_HAVE_DNNL

// A row-major float matrix of rows x cols with leading dimension ld, rounded to a contiguous
// bfloat16 copy.
torch::Tensor bf16_copy(const float* p, int64_t rows, int64_t cols, int64_t ld) {
  const torch::Tensor f = torch::from_blob(const_cast<float*>(p), {rows, cols}, {ld, 1}, torch::kFloat);
  return f.to(torch::kBFloat16).contiguous();
}

// The bfloat16 copies of the layers' weights made while this thread's CpuBf16Products scope is
// alive: the observe loop and the imagination read each weight at every step, so it is rounded
// once per update instead of once per product. A copy is used while its weight's version counter
// (bumped by every in-place update: the optimisers, the EMA) is unchanged, and it holds the
// weight, so that no other tensor takes the weight's address while the copy exists.
struct Bf16Weight {
  torch::Tensor weight;
  int64_t version;
  torch::Tensor copy;
};
using Bf16WeightKey = std::tuple<const float*, int64_t, int64_t, int64_t>;
thread_local std::map<Bf16WeightKey, Bf16Weight> bf16_weights;

// bf16_copy of a matrix inside `weight` (its data, of a layer's weight or a view of one), kept
// for the scope.
const torch::Tensor& bf16_weight_copy(const torch::Tensor& weight, const float* p, int64_t rows, int64_t cols,
                                      int64_t ld) {
  Bf16Weight& entry = bf16_weights[Bf16WeightKey{p, rows, cols, ld}];
  if (!entry.copy.defined() || entry.version != weight._version()) {
    entry = Bf16Weight{weight, weight._version(), bf16_copy(p, rows, cols, ld)};
  }
  return entry.copy;
}

// One oneDNN matmul primitive per shape and layout, made on first use (making a primitive
// descriptor costs more than a small product), with the operands' descriptors it was made for.
using Bf16Key = std::tuple<int64_t, int64_t, int64_t, char, char, int64_t, float>;

struct Bf16Matmul {
  dnnl::memory::desc a, b, c;
  dnnl::matmul product;
};

const Bf16Matmul& bf16_matmul(const dnnl::engine& engine, const Bf16Key& key) {
  static std::mutex mutex;
  static std::map<Bf16Key, Bf16Matmul> made;
  const std::lock_guard<std::mutex> lock(mutex);
  auto it = made.find(key);
  if (it != made.end()) return it->second;
  const auto [m, n, k, ta, tb, ldc, beta] = key;
  using dt = dnnl::memory::data_type;
  // op(A) (m, k) and op(B) (k, n) over their contiguous bf16 copies; C (m, n) float32, row stride ldc.
  const dnnl::memory::desc a_md({m, k}, dt::bf16, ta == 'N' ? dnnl::memory::dims{k, 1} : dnnl::memory::dims{1, m});
  const dnnl::memory::desc b_md({k, n}, dt::bf16, tb == 'N' ? dnnl::memory::dims{n, 1} : dnnl::memory::dims{1, k});
  const dnnl::memory::desc c_md({m, n}, dt::f32, dnnl::memory::dims{ldc, 1});
  dnnl::primitive_attr attr;
  if (beta != 0.0f) {  // C = A B + beta C: the sum post-op
    dnnl::post_ops ops;
    ops.append_sum(beta);
    attr.set_post_ops(ops);
  }
#if DNNL_VERSION_MAJOR >= 3
  const dnnl::matmul::primitive_desc pd(engine, a_md, b_md, c_md, attr);
#else
  const dnnl::matmul::primitive_desc pd(dnnl::matmul::desc(a_md, b_md, c_md), attr, engine);
#endif
  return made.emplace(key, Bf16Matmul{a_md, b_md, c_md, dnnl::matmul(pd)}).first->second;
}

// sgemm's contract (below) with both operands rounded to bfloat16 and float32 sums: oneDNN's
// bf16 kernels (AVX512_BF16, AMX), for precision bf16 on the CPU.
void bf16_gemm(char ta, char tb, int64_t m, int64_t n, int64_t k, const float* a, int64_t lda, const float* b,
               int64_t ldb, float beta, float* c, int64_t ldc, const torch::Tensor* b_weight) {
  static const dnnl::engine engine(dnnl::engine::kind::cpu, 0);
  torch::Tensor a16 = ta == 'N' ? bf16_copy(a, m, k, lda) : bf16_copy(a, k, m, lda);
  const int64_t b_rows = tb == 'N' ? k : n, b_cols = tb == 'N' ? n : k;
  torch::Tensor b16 = b_weight ? bf16_weight_copy(*b_weight, b, b_rows, b_cols, ldb) : bf16_copy(b, b_rows, b_cols, ldb);
  const Bf16Matmul& mm = bf16_matmul(engine, Bf16Key{m, n, k, ta, tb, ldc, beta});
  dnnl::memory a_mem(mm.a, engine, a16.data_ptr()), b_mem(mm.b, engine, b16.data_ptr()), c_mem(mm.c, engine, c);
  dnnl::stream stream(engine);
  mm.product.execute(stream, {{DNNL_ARG_SRC, a_mem}, {DNNL_ARG_WEIGHTS, b_mem}, {DNNL_ARG_DST, c_mem}});
  stream.wait();
  count_flops(2 * m * n * k);
}

// C (m x n, leading dimension ldc) = op(A) @ op(B) + beta C, row-major, as dnnl_sgemm computes it;
// in bfloat16 products while this thread holds CpuBf16Products(true). b_weight: the layer weight
// (or view of one) whose data B is, if it is one.
void sgemm(char ta, char tb, int64_t m, int64_t n, int64_t k, const float* a, int64_t lda, const float* b,
           int64_t ldb, float beta, float* c, int64_t ldc, const torch::Tensor* b_weight = nullptr) {
  if (bf16_products) return bf16_gemm(ta, tb, m, n, k, a, lda, b, ldb, beta, c, ldc, b_weight);
  const dnnl_status_t st = dnnl_sgemm(ta, tb, m, n, k, 1.0f, a, lda, b, ldb, beta, c, ldc);
  TORCH_CHECK(st == dnnl_success, "dnnl_sgemm failed with status ", static_cast<int>(st));
  count_flops(2 * m * n * k);
}

// w with unit stride along its rows and a row stride of at least a row (the layout dnnl_sgemm
// reads; a column block of a wider matrix keeps its row stride), copied only when it is not.
torch::Tensor row_major(const torch::Tensor& w) {
  if (w.stride(1) == 1 && w.stride(0) >= w.size(1)) return w;
  // Not contiguous(): a tensor with one row counts as contiguous whatever its row stride.
  return torch::empty(w.sizes(), w.options()).copy_(w);
}

// y = x2d @ w^T + b on (M, in) rows; b may be undefined.
torch::Tensor product(const torch::Tensor& x2d, const torch::Tensor& w_in, const torch::Tensor& b) {
  const torch::Tensor w = row_major(w_in);
  const int64_t m = x2d.size(0), k = x2d.size(1), n = w.size(0);
  // With a bias, C starts as the bias rows and the product is added to it (beta 1), as addmm does.
  torch::Tensor y = b.defined() ? b.expand({m, n}).contiguous() : torch::empty({m, n}, x2d.options());
  sgemm('N', 'T', m, n, k, x2d.data_ptr<float>(), k, w.data_ptr<float>(), w.stride(0), b.defined() ? 1.0f : 0.0f,
        y.data_ptr<float>(), n, w.is_same(w_in) ? &w : nullptr);
  return y;
}

// dx = dy @ w for contiguous dy (M, out).
torch::Tensor input_grad(const torch::Tensor& dy, const torch::Tensor& w_in) {
  const torch::Tensor w = row_major(w_in);
  const int64_t m = dy.size(0), k = w.size(1), n = w.size(0);
  torch::Tensor dx = torch::empty({m, k}, dy.options());
  sgemm('N', 'N', m, k, n, dy.data_ptr<float>(), n, w.data_ptr<float>(), w.stride(0), 0.0f, dx.data_ptr<float>(), k,
        w.is_same(w_in) ? &w : nullptr);
  return dx;
}

// dw = dy^T @ x + beta dw for contiguous dy (M, out), x (M, in) and dw (out, in).
void add_weight_grad(torch::Tensor& dw, const torch::Tensor& dy, const torch::Tensor& x, float beta) {
  const int64_t m = dy.size(0), k = x.size(1), n = dy.size(1);
  sgemm('T', 'N', n, k, m, dy.data_ptr<float>(), n, x.data_ptr<float>(), k, beta, dw.data_ptr<float>(), k);
}

// dw = dy^T @ x for contiguous dy (M, out) and x (M, in).
torch::Tensor weight_grad(const torch::Tensor& dy, const torch::Tensor& x) {
  torch::Tensor dw = torch::empty({dy.size(1), x.size(1)}, dy.options());
  add_weight_grad(dw, dy, x, 0.0f);
  return dw;
}

// dw = sum_k dy_k^T @ blocks_k, dy's rows cut into the blocks' row counts in order.
torch::Tensor weight_grad_over_blocks(const torch::Tensor& dy, const std::vector<torch::Tensor>& blocks) {
  torch::Tensor dw = torch::empty({dy.size(1), blocks.front().size(1)}, dy.options());
  int64_t row = 0;
  for (const torch::Tensor& block : blocks) {
    add_weight_grad(dw, dy.narrow(0, row, block.size(0)), block, row == 0 ? 0.0f : 1.0f);
    row += block.size(0);
  }
  TORCH_CHECK(row == dy.size(0), "linear_wt_over_blocks: the blocks hold ", row, " rows, the product ", dy.size(0));
  return dw;
}

// y = x @ w^T + b on (M, in) rows. The backward computes only the gradients that are needed;
// it is not itself differentiable (no double backward). `blocks`: none, or x's rows as separate
// tensors (linear_wt_over_blocks), which the weight's gradient then reads instead of x.
struct DnnlLinear : public torch::autograd::Function<DnnlLinear> {
  static torch::Tensor forward(torch::autograd::AutogradContext* ctx, const torch::Tensor& x2d,
                               const torch::Tensor& w_in, const c10::optional<torch::Tensor>& b,
                               const c10::IValue& blocks) {
    const bool bias = b.has_value() && b->defined();
    torch::Tensor y = product(x2d, w_in, bias ? *b : torch::Tensor());
    // The input only for the weight's gradient: a frozen weight (the world model in the actor's
    // imagination, agent/actor_critic.cpp) needs just itself for dx, and its input would
    // otherwise live as long as the graph.
    const bool keep_x = w_in.requires_grad() && blocks.isNone();
    ctx->save_for_backward({keep_x ? x2d : torch::Tensor(), w_in});
    if (w_in.requires_grad() && !blocks.isNone()) ctx->saved_data["blocks"] = blocks;
    ctx->saved_data["bias"] = bias;
    return y;
  }

  static torch::autograd::variable_list backward(torch::autograd::AutogradContext* ctx,
                                                 torch::autograd::variable_list grads) {
    const auto saved = ctx->get_saved_variables();
    const torch::Tensor dy = grads[0].contiguous();
    torch::Tensor dx, dw, db;
    if (ctx->needs_input_grad(0)) dx = input_grad(dy, saved[1]);
    if (ctx->needs_input_grad(1)) {  // x or the blocks were kept: the weight required a gradient
      dw = ctx->saved_data.count("blocks") ? weight_grad_over_blocks(dy, ctx->saved_data["blocks"].toTensorVector())
                                           : weight_grad(dy, saved[0]);
    }
    if (ctx->saved_data["bias"].toBool() && ctx->needs_input_grad(2)) db = dy.sum(0);
    return {dx, dw, db, torch::Tensor()};
  }
};

// An undefined tensor cannot be a Function's input: no bias passes as nullopt.
c10::optional<torch::Tensor> optional_bias(const torch::Tensor& b) {
  return b.defined() ? c10::optional<torch::Tensor>(b) : c10::nullopt;
}

// product2d on x's rows as one contiguous (M, in) matrix, its (M, out) result shaped as x with
// the last axis out.
template <class Product2d>
torch::Tensor over_rows(const torch::Tensor& x, int64_t out, const Product2d& product2d) {
  std::vector<int64_t> shape(x.sizes().begin(), x.sizes().end());
  shape.back() = out;
  return product2d(x.reshape({-1, x.size(-1)}).contiguous()).view(shape);
}

bool takes_dnnl(const torch::Tensor& x, const torch::Tensor& w, const torch::Tensor& b) {
  if (choice().load(std::memory_order_relaxed) != CpuMatmul::kDnnl) return false;
  if (!x.is_cpu() || !w.is_cpu() || x.scalar_type() != torch::kFloat || w.scalar_type() != torch::kFloat) return false;
  if (b.defined() && (!b.is_cpu() || b.scalar_type() != torch::kFloat)) return false;
  return x.dim() >= 1 && x.numel() > 0 && w.size(0) > 0 && w.size(1) > 0;
}

// What the steps of one StepLinear leave for its weight's backward: each step's input and output
// gradient, in the order the backward reaches them.
struct StepRows : torch::CustomClassHolder {
  explicit StepRows(bool weight_takes_grad) : weight_takes_grad(weight_takes_grad) {}
  const bool weight_takes_grad;  // the weight takes a gradient, so the steps keep their inputs (else only the bias)
  std::mutex mutex;
  std::vector<torch::Tensor> inputs, output_grads;
};

c10::intrusive_ptr<StepRows> step_rows(const c10::IValue& v) {
  return c10::static_intrusive_pointer_cast<StepRows>(v.toCapsule());
}

// One step's product: as DnnlLinear, but its backward returns only dx and keeps (x, dy) for
// StepWeights's backward, which the autograd engine runs after every step's (each step's node
// consumes its output).
struct StepProduct : public torch::autograd::Function<StepProduct> {
  static torch::Tensor forward(torch::autograd::AutogradContext* ctx, const torch::Tensor& x2d,
                               const torch::Tensor& w, const c10::optional<torch::Tensor>& b,
                               const c10::IValue& steps) {
    ctx->save_for_backward({step_rows(steps)->weight_takes_grad ? x2d : torch::Tensor(), w});
    ctx->saved_data["steps"] = steps;
    return product(x2d, w, b.value_or(torch::Tensor()));
  }

  static torch::autograd::variable_list backward(torch::autograd::AutogradContext* ctx,
                                                 torch::autograd::variable_list grads) {
    const auto saved = ctx->get_saved_variables();
    const torch::Tensor dy = grads[0].contiguous();
    torch::Tensor dx;
    if (ctx->needs_input_grad(0)) dx = input_grad(dy, saved[1]);
    if (ctx->needs_input_grad(1) || ctx->needs_input_grad(2)) {
      const auto steps = step_rows(ctx->saved_data["steps"]);
      std::lock_guard<std::mutex> lock(steps->mutex);
      steps->inputs.push_back(saved[0]);
      steps->output_grads.push_back(dy);
    }
    return {dx, torch::Tensor(), torch::Tensor(), torch::Tensor()};
  }
};

// The weight (and bias) as the steps see them: views whose backward, reached once every step's
// backward has run, is the gradient over all steps' rows at once.
struct StepWeights : public torch::autograd::Function<StepWeights> {
  static torch::autograd::variable_list forward(torch::autograd::AutogradContext* ctx, const torch::Tensor& w,
                                                const c10::optional<torch::Tensor>& b, const c10::IValue& steps) {
    ctx->set_materialize_grads(false);  // the steps pass no gradient here; no zero tensors for them
    ctx->saved_data["steps"] = steps;
    ctx->saved_data["bias"] = b.has_value();
    if (!b.has_value()) return {w};
    return {w, *b};
  }

  static torch::autograd::variable_list backward(torch::autograd::AutogradContext* ctx,
                                                 torch::autograd::variable_list grads) {
    const auto steps = step_rows(ctx->saved_data["steps"]);
    torch::Tensor dw, db;
    {
      std::lock_guard<std::mutex> lock(steps->mutex);
      if (!steps->inputs.empty()) {
        // The steps arrive last to first; summing the rows first to last is the forward's order.
        std::reverse(steps->inputs.begin(), steps->inputs.end());
        std::reverse(steps->output_grads.begin(), steps->output_grads.end());
        const torch::Tensor dy = torch::cat(steps->output_grads, 0);
        if (ctx->needs_input_grad(0)) dw = weight_grad(dy, torch::cat(steps->inputs, 0));
        if (ctx->saved_data["bias"].toBool() && ctx->needs_input_grad(1)) db = dy.sum(0);
        steps->inputs.clear();  // a second backward (retain_graph) collects its own
        steps->output_grads.clear();
      }
    }
    // A use of the views outside StepLinear would pass its gradient here: add it.
    if (grads[0].defined()) dw = dw.defined() ? dw + grads[0] : grads[0];
    if (grads.size() > 1 && grads[1].defined()) db = db.defined() ? db + grads[1] : grads[1];
    return {dw, db, torch::Tensor()};
  }
};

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
  if (takes_dnnl(x, w, b))
    return over_rows(x, w.size(0), [&](const torch::Tensor& x2d) {
      return DnnlLinear::apply(x2d, w, optional_bias(b), c10::IValue());
    });
#endif
  count_product_flops(2 * (x.numel() / std::max<int64_t>(x.size(-1), 1)) * w.size(0) * w.size(1), x, w);
  return torch::linear(x, w, b);
}

torch::Tensor linear_wt_over_blocks(const torch::Tensor& x, const std::vector<torch::Tensor>& blocks,
                                    const torch::Tensor& w, const torch::Tensor& b) {
#ifdef HRSSM_HAVE_DNNL
  const auto fits = [&](const torch::Tensor& block) {
    return block.dim() == 2 && block.size(1) == w.size(1) && block.size(0) > 0 && block.is_contiguous() &&
           block.is_cpu() && block.scalar_type() == torch::kFloat;
  };
  if (takes_dnnl(x, w, b) && !blocks.empty() && std::all_of(blocks.begin(), blocks.end(), fits)) {
    int64_t rows = 0;
    std::vector<torch::Tensor> detached;
    detached.reserve(blocks.size());
    for (const torch::Tensor& block : blocks) {
      rows += block.size(0);
      detached.push_back(block.detach());
    }
    TORCH_CHECK(rows * x.size(-1) == x.numel(), "linear_wt_over_blocks: the blocks hold ", rows, " rows, x ",
                x.numel() / x.size(-1));
    const c10::IValue kept(std::move(detached));
    return over_rows(x, w.size(0), [&](const torch::Tensor& x2d) { return DnnlLinear::apply(x2d, w, optional_bias(b), kept); });
  }
#endif
  return linear_wt(x, w, b);
}

StepLinear::StepLinear(const torch::Tensor& w, const torch::Tensor& b) : w_(w), b_(b) {
#ifdef HRSSM_HAVE_DNNL
  const bool wanted = torch::GradMode::is_enabled() && (w.requires_grad() || (b.defined() && b.requires_grad()));
  if (!wanted || !takes_dnnl(/*x=*/w, w, b)) return;  // the inputs come later: w stands in for their device and type
  grads_ = c10::IValue::make_capsule(c10::make_intrusive<StepRows>(w.requires_grad()));
  const torch::autograd::variable_list views = StepWeights::apply(w, optional_bias(b), grads_);
  w_ = views[0];
  if (b.defined()) b_ = views[1];
#endif
}

torch::Tensor StepLinear::operator()(const torch::Tensor& x) const {
#ifdef HRSSM_HAVE_DNNL
  if (deferred() && takes_dnnl(x, w_, b_))
    return over_rows(x, w_.size(0), [&](const torch::Tensor& x2d) { return StepProduct::apply(x2d, w_, optional_bias(b_), grads_); });
#endif
  return linear_wt(x, w_, b_);
}

void set_flop_counting(bool on) {
  if (on) flops.store(0);
  flop_counting.store(on);
}

int64_t counted_flops() { return flops.load(); }

void count_product_flops(int64_t forward_flops, const torch::Tensor& input, const torch::Tensor& weight) {
  if (!flop_counting.load(std::memory_order_relaxed)) return;
  const bool grad = torch::GradMode::is_enabled();
  const int64_t products = 1 + (grad && input.requires_grad()) + (grad && weight.requires_grad());
  count_flops(products * forward_flops);
}

bool cpu_has_bf16_products() {
#if defined(HRSSM_HAVE_DNNL) && defined(__GNUC__) && defined(__x86_64__)
  static const bool has = __builtin_cpu_supports("avx512bf16");  // CPUs with AMX-BF16 have it too
  return has;
#else
  return false;
#endif
}

CpuBf16Products::CpuBf16Products(bool on) : was_(bf16_products) {
  if (on && !cpu_has_bf16_products())
    throw UsageError("precision bf16 on the CPU needs oneDNN (libdnnl-dev) and a CPU with AVX512_BF16; use precision 32");
  bf16_products = on;
}

CpuBf16Products::~CpuBf16Products() {
  bf16_products = was_;
#ifdef HRSSM_HAVE_DNNL
  if (!bf16_products) bf16_weights.clear();
#endif
}

bool cpu_bf16_products() { return bf16_products; }

torch::Tensor bf16_product(const torch::Tensor& x2d, const torch::Tensor& w_in) {
  if (!cpu_has_bf16_products()) throw UsageError("bf16 products need oneDNN and a CPU with AVX512_BF16");
  TORCH_CHECK(x2d.dim() == 2 && w_in.dim() == 2 && x2d.size(1) == w_in.size(1), "bf16_product: x (M, K) and w (N, K)");
  TORCH_CHECK(x2d.is_cpu() && w_in.is_cpu() && x2d.scalar_type() == torch::kFloat && w_in.scalar_type() == torch::kFloat,
              "bf16_product: float32 CPU tensors");
#ifdef HRSSM_HAVE_DNNL
  const torch::Tensor x = x2d.contiguous(), w = row_major(w_in);
  const int64_t m = x.size(0), k = x.size(1), n = w.size(0);
  torch::Tensor y = torch::empty({m, n}, x.options());
  bf16_gemm('N', 'T', m, n, k, x.data_ptr<float>(), k, w.data_ptr<float>(), w.stride(0), 0.0f, y.data_ptr<float>(), n, nullptr);
  return y;
#else
  return {};
#endif
}

void count_conv_flops(const torch::Tensor& x, const torch::Tensor& weight, const torch::Tensor& y) {
  if (!flop_counting.load(std::memory_order_relaxed)) return;
  count_product_flops(2 * y.numel() * weight.size(1) * weight.size(2) * weight.size(3), x, weight);
}

torch::Tensor conv2d(const torch::Tensor& x, const torch::Tensor& weight, const torch::Tensor& bias,
                     int64_t stride, int64_t padding) {
  torch::Tensor y;
  if (bf16_products && x.is_cpu() && x.scalar_type() == torch::kFloat) {
    // to() keeps the channels-last layout the encoder and decoder run their maps in.
    const auto bf16 = [](const torch::Tensor& t) { return t.defined() ? t.to(torch::kBFloat16) : t; };
    y = torch::conv2d(bf16(x), bf16(weight), bf16(bias), stride, padding).to(torch::kFloat);
  } else {
    y = torch::conv2d(x, weight, bias, stride, padding);
  }
  count_conv_flops(x, weight, y);
  return y;
}

}  // namespace hrssm::nn
