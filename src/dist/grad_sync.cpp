#include "dist/grad_sync.h"

namespace hrssm::dist {
namespace {

// Whether `g` already is the bucket's memory at `offset`, laid out as `p` (the .grad alias of an
// earlier call that backward accumulated into).
bool aliases(const torch::Tensor& g, const torch::Tensor& p, const torch::Tensor& flat, int64_t offset) {
  return g.defined() && g.strides() == p.strides() &&
         g.data_ptr() == static_cast<void*>(static_cast<char*>(flat.data_ptr()) + offset * flat.element_size());
}

}  // namespace

GradAverager::GradAverager(Group& group, std::vector<torch::Tensor> params, int64_t bucket_bytes)
    : group_(group), params_(std::move(params)), inverse_size_(1.0 / static_cast<double>(group.size())) {
  TORCH_CHECK(!params_.empty(), "GradAverager: no parameters");
  const auto options = params_.front().options().requires_grad(false);
  std::vector<std::vector<Slot>> plan(1);
  int64_t filled = 0;
  const int64_t element = static_cast<int64_t>(params_.front().element_size());
  for (size_t i = 0; i < params_.size(); ++i) {
    const torch::Tensor& p = params_[i];
    TORCH_CHECK(p.scalar_type() == params_.front().scalar_type() && p.device() == params_.front().device(),
                "GradAverager: all parameters must share one dtype and device");
    TORCH_CHECK(p.is_non_overlapping_and_dense(), "GradAverager: a parameter is not dense in memory");
    if (filled > 0 && (filled + p.numel()) * element > bucket_bytes) {
      plan.emplace_back();
      filled = 0;
    }
    plan.back().push_back({i, filled, p.numel()});
    filled += p.numel();
  }
  for (size_t b = 0; b < plan.size(); ++b) {
    const int64_t n = plan[b].back().offset + plan[b].back().numel + (b + 1 == plan.size() ? 1 : 0);
    buckets_.push_back({torch::zeros({n}, options), std::move(plan[b])});
  }
}

torch::Tensor GradAverager::average(const torch::Tensor& scalar) {
  torch::NoGradGuard no_grad;
  for (Bucket& b : buckets_) {
    for (const Slot& s : b.slots) {
      torch::Tensor& p = params_[s.param];
      const torch::Tensor g = p.grad();
      if (aliases(g, p, b.flat, s.offset)) continue;  // backward wrote into the bucket itself
      // From now on .grad is the bucket's memory: a plain alias of its storage (set_, not a
      // view, so that optimisers may detach_() and zero_() it like any gradient), with the
      // parameter's strides. A channels-last conv kernel (world/encoder.cpp) then gets a
      // channels-last gradient: backward accumulates into it in place, where a contiguous one
      // broke LibTorch's gradient layout contract (a warning, and a new .grad every step).
      torch::Tensor alias = torch::empty({0}, b.flat.options())
                                .set_(b.flat.storage(), b.flat.storage_offset() + s.offset, p.sizes(), p.strides());
      if (g.defined())
        alias.copy_(g);
      else
        alias.zero_();
      p.mutable_grad() = alias;
    }
  }
  Bucket& last = buckets_.back();
  last.flat.narrow(0, last.flat.numel() - 1, 1).copy_(scalar.detach().reshape({1}).to(last.flat.dtype()));
  for (Bucket& b : buckets_) {
    group_.all_reduce_sum(b.flat);
    b.flat.mul_(inverse_size_);
  }
  return last.flat[last.flat.numel() - 1].clone();
}

void GradAverager::zero_grad() {
  torch::NoGradGuard no_grad;
  for (Bucket& b : buckets_) {
    b.flat.zero_();
    for (const Slot& s : b.slots) {
      torch::Tensor& p = params_[s.param];
      torch::Tensor& g = p.mutable_grad();
      if (!g.defined() || aliases(g, p, b.flat, s.offset)) continue;
      g.detach_();  // as LibTorch 1.13's Optimizer::zero_grad
      g.zero_();
    }
  }
}

void zero_grad(torch::optim::Optimizer& optimizer, GradAverager* sync) {
  if (sync)
    sync->zero_grad();
  else
    optimizer.zero_grad();
}

}  // namespace hrssm::dist
