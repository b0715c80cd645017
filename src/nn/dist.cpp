#include "nn/dist.h"

#include <cmath>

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
  const auto dtype = y.scalar_type();
  return torch::one_hot(below, n).to(dtype) * weight_below.unsqueeze(-1) +
         torch::one_hot(above, n).to(dtype) * weight_above.unsqueeze(-1);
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

OneHotDist::OneHotDist(const torch::Tensor& logits, double unimix) {
  if (unimix > 0.0) {
    const double k = static_cast<double>(logits.size(-1));
    probs_ = torch::softmax(logits, -1) * (1.0 - unimix) + unimix / k;
    log_probs_ = torch::log(probs_);
  } else {
    log_probs_ = torch::log_softmax(logits, -1);
    probs_ = log_probs_.exp();
  }
}

torch::Tensor straight_through_one_hot(const torch::Tensor& index, const torch::Tensor& probs) {
  const torch::Tensor onehot = torch::one_hot(index, probs.size(-1)).to(probs.scalar_type()).view(probs.sizes());
  return onehot + probs - probs.detach();
}

torch::Tensor OneHotDist::sample() const {
  const int64_t k = probs_.size(-1);
  const torch::Tensor flat = probs_.detach().reshape({-1, k});
  const torch::Tensor index = torch::multinomial(flat, 1, /*replacement=*/true).squeeze(-1);
  return straight_through_one_hot(index, probs_);
}

torch::Tensor OneHotDist::mode() const {
  const int64_t k = log_probs_.size(-1);
  const torch::Tensor onehot = torch::one_hot(log_probs_.argmax(-1), k).to(log_probs_.scalar_type());
  return onehot + log_probs_ - log_probs_.detach();
}

torch::Tensor OneHotDist::log_prob(const torch::Tensor& onehot) const {
  return (onehot * log_probs_).sum({-2, -1});
}

torch::Tensor OneHotDist::entropy() const { return -(probs_ * log_probs_).sum({-2, -1}); }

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
