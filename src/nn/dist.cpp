#include "nn/dist.h"

#include <atomic>
#include <cmath>
#include <mutex>
#include <vector>

namespace hrssm::nn {

torch::Tensor symlog(const torch::Tensor& x) { return torch::sign(x) * torch::log1p(x.abs()); }

torch::Tensor symexp(const torch::Tensor& y) { return torch::sign(y) * torch::expm1(y.abs()); }

torch::Tensor disc_bins(const torch::TensorOptions& options) {
  return torch::linspace(kDiscLow, kDiscHigh, kDiscBins, options);
}

torch::Tensor twohot(const torch::Tensor& y, const torch::Tensor& bins) {
  const int64_t n = bins.size(0);
  const torch::Tensor yy = y.unsqueeze(-1);
  // Index of the last bin <= y and of the first bin > y, both clipped into range.
  torch::Tensor below = (bins <= yy).sum(-1) - 1;
  torch::Tensor above = n - (bins > yy).sum(-1);
  below = below.clamp(0, n - 1);
  above = above.clamp(0, n - 1);
  const torch::Tensor equal = below == above;  // outside the bin range
  const torch::Tensor one = torch::ones_like(y);
  const torch::Tensor dist_below = torch::where(equal, one, (bins.index({below}) - y).abs());
  const torch::Tensor dist_above = torch::where(equal, one, (bins.index({above}) - y).abs());
  const torch::Tensor total = dist_below + dist_above;
  const torch::Tensor weight_below = dist_above / total;
  const torch::Tensor weight_above = dist_below / total;
  // The two weights scattered into zeros: the values of one_hot(below) * w_below +
  // one_hot(above) * w_above (x + 0 = x; where below == above, w_below + w_above in that order),
  // without two int64 one-hot tensors, their range checks (a host sync each on a GPU), their
  // conversions and three full-size products and sums.
  std::vector<int64_t> shape = below.sizes().vec();
  shape.push_back(n);
  return torch::zeros(shape, y.options())
      .scatter_(-1, below.unsqueeze(-1), weight_below.unsqueeze(-1))
      .scatter_add_(-1, above.unsqueeze(-1), weight_above.unsqueeze(-1));
}

DiscDist::DiscDist(torch::Tensor logits, torch::Tensor bins)
    : logits_(std::move(logits)), bins_(std::move(bins)) {
  if (!bins_.defined()) bins_ = disc_bins(logits_.options());
}

torch::Tensor DiscDist::mean() const {
  return symexp((torch::softmax(logits_, -1) * bins_).sum(-1));
}

torch::Tensor DiscDist::log_prob(const torch::Tensor& x) const {
  const torch::Tensor target = twohot(symlog(x.detach()), bins_);
  return (target * torch::log_softmax(logits_, -1)).sum(-1);
}

OneHotDist::OneHotDist(const torch::Tensor& logits, double unimix, bool with_log_probs) {
  if (unimix > 0.0) {
    const double k = static_cast<double>(logits.size(-1));
    probs_ = torch::softmax(logits, -1) * (1.0 - unimix) + unimix / k;
    if (with_log_probs) log_probs_ = torch::log(probs_);
  } else {
    log_probs_ = torch::log_softmax(logits, -1);
    probs_ = log_probs_.exp();
  }
}

namespace {

// One-hot of `index` (any shape with one entry per row of `like`'s last axis) in `like`'s shape and
// type: ones scattered into zeros, the values of torch::one_hot(index).to(type) without its range
// check (two reductions, a host sync each on a GPU) and the int64 tensor.
torch::Tensor one_hot_like(const torch::Tensor& index, const torch::Tensor& like) {
  const auto rows = like.sizes().slice(0, like.dim() - 1);
  return torch::zeros(like.sizes(), like.options()).scatter_(-1, index.reshape(rows).unsqueeze(-1), 1.0);
}

// One flag per device that sampled with a deferred check: whether a non-finite row was seen.
struct DeferredFlags {
  std::mutex mutex;
  std::vector<torch::Tensor> flags;
};

DeferredFlags& deferred_flags() {
  static DeferredFlags f;
  return f;
}

void record_nonfinite(const torch::Tensor& any_bad) {
  // The flags are normal tensors, so that draws inside the policy's InferenceMode and in a
  // training step (outside it) can both update them in place.
  const c10::InferenceMode normal_tensors(false);
  DeferredFlags& f = deferred_flags();
  std::lock_guard<std::mutex> lock(f.mutex);
  for (torch::Tensor& flag : f.flags)
    if (flag.device() == any_bad.device()) {
      flag.logical_or_(any_bad);
      return;
    }
  f.flags.push_back(any_bad.clone());
}

std::atomic<bool> g_defer_cpu_checks{false};

const char* const kNonFiniteMessage =
    "the probabilities of a categorical draw are NaN or Inf (non-finite logits: the network's weights are no "
    "longer finite)";

}  // namespace

NonFiniteLogits::NonFiniteLogits() : std::runtime_error(kNonFiniteMessage) {}

torch::Tensor checked_for_sampling(const torch::Tensor& probs, bool defer) {
  if (!defer) {
    if (!torch::isfinite(probs).all().item<bool>()) throw NonFiniteLogits();
    return probs;
  }
  const torch::Tensor row_ok = torch::isfinite(probs).all(-1, /*keepdim=*/true);
  record_nonfinite(row_ok.logical_not().any());
  return torch::where(row_ok, probs, torch::ones_like(probs));
}

torch::Tensor checked_for_sampling(const torch::Tensor& probs) {
  return checked_for_sampling(probs, probs.is_cuda() || g_defer_cpu_checks.load());
}

void defer_cpu_sampling_checks(bool defer) { g_defer_cpu_checks.store(defer); }

void throw_if_nonfinite_sampled() {
  DeferredFlags& f = deferred_flags();
  std::lock_guard<std::mutex> lock(f.mutex);
  bool seen = false;
  for (torch::Tensor& flag : f.flags) {
    seen = seen || flag.item<bool>();
    flag.zero_();
  }
  if (seen) throw NonFiniteLogits();
}

torch::Tensor straight_through_one_hot(const torch::Tensor& index, const torch::Tensor& probs) {
  return one_hot_like(index, probs) + probs - probs.detach();
}

torch::Tensor OneHotDist::sample() const {
  const int64_t k = probs_.size(-1);
  const torch::Tensor flat = checked_for_sampling(probs_.detach().reshape({-1, k}));
  const torch::Tensor index = torch::multinomial(flat, 1, /*replacement=*/true).squeeze(-1);
  return straight_through_one_hot(index, probs_);
}

const torch::Tensor& OneHotDist::log_probs() const {
  TORCH_CHECK(log_probs_.defined(), "OneHotDist: built without log-probs (with_log_probs false)");
  return log_probs_;
}

torch::Tensor OneHotDist::mode() const {
  const torch::Tensor& lp = log_probs();
  return one_hot_like(lp.argmax(-1), lp) + lp - lp.detach();
}

torch::Tensor OneHotDist::log_prob(const torch::Tensor& onehot) const {
  return (onehot * log_probs()).sum({-2, -1});
}

torch::Tensor OneHotDist::entropy() const { return -(probs_ * log_probs()).sum({-2, -1}); }

torch::Tensor kl_divergence(const OneHotDist& p, const OneHotDist& q) {
  return (p.probs() * (p.log_probs() - q.log_probs())).sum({-2, -1});
}

torch::Tensor BernoulliDist::mean() const { return torch::sigmoid(logits_); }

torch::Tensor BernoulliDist::mode() const {
  const torch::Tensor m = mean();
  return torch::round(m).detach() + m - m.detach();
}

torch::Tensor BernoulliDist::log_prob(const torch::Tensor& x) const {
  const torch::Tensor log_p1 = -torch::softplus(-logits_);
  const torch::Tensor log_p0 = -torch::softplus(logits_);
  return (x * log_p1 + (1.0 - x) * log_p0).sum(-1);
}

ActorNormal::ActorNormal(const torch::Tensor& raw, double min_std, double max_std) {
  const auto parts = raw.chunk(2, -1);
  mean_ = torch::tanh(parts[0]);
  std_ = (max_std - min_std) * torch::sigmoid(parts[1] + 2.0) + min_std;
}

torch::Tensor ActorNormal::rsample() const {
  return mean_ + std_ * torch::randn_like(mean_);
}

torch::Tensor ActorNormal::log_prob(const torch::Tensor& x) const {
  const double half_log_two_pi = 0.5 * std::log(2.0 * M_PI);
  const torch::Tensor z = (x - mean_) / std_;
  return (-0.5 * z * z - torch::log(std_) - half_log_two_pi).sum(-1);
}

torch::Tensor ActorNormal::entropy() const {
  const double half_log_two_pi_e = 0.5 + 0.5 * std::log(2.0 * M_PI);
  return (torch::log(std_) + half_log_two_pi_e).sum(-1);
}

}  // namespace hrssm::nn
