// Distributions used by the world model and the actor-critic (docs/spec.md §3.3-3.5).
//
// All are thin value types over tensors; sampling draws only from torch's generator.
#pragma once

#include <torch/torch.h>

#include <stdexcept>
#include <string>

namespace hrssm::nn {

// symlog(x) = sign(x) ln(1+|x|), symexp(y) = sign(y) (e^|y| - 1).
torch::Tensor symlog(const torch::Tensor& x);
torch::Tensor symexp(const torch::Tensor& y);

// The 255 bins linspace(-20, 20) of the symlog twohot head, on the given device.
constexpr int64_t kDiscBins = 255;
constexpr double kDiscLow = -20.0;
constexpr double kDiscHigh = 20.0;
torch::Tensor disc_bins(const torch::TensorOptions& options = torch::kFloat32);

// Twohot encoding of y (already in symlog space) over `bins`: (...) -> (..., nbins). Values
// outside the range put all mass on the end bin; an exact bin hit puts weight 1 on that bin.
torch::Tensor twohot(const torch::Tensor& y, const torch::Tensor& bins);

// Sampling from probabilities that non-finite parameters turned into NaN or Inf: the run has
// diverged (the driver stops it with exit code 3), which is not a bug of the program.
class NonFiniteLogits : public std::runtime_error {
 public:
  NonFiniteLogits();  // what every check below throws
  explicit NonFiniteLogits(const std::string& what) : std::runtime_error(what) {}
};

// `probs` (rows, K) checked for NaN and Inf before torch::multinomial draws from it. LibTorch 2.x
// checks multinomial's input with a device-side assert on CUDA, which ends the process's CUDA
// context instead of throwing, so the check comes first. `defer` false (the CPU's default):
// NonFiniteLogits at once. `defer` true (CUDA's default: no host sync per draw): rows with a
// non-finite entry are drawn from uniformly instead, and a flag on the device records it for
// throw_if_nonfinite_sampled().
torch::Tensor checked_for_sampling(const torch::Tensor& probs, bool defer);
// Deferred on CUDA, and on the CPU too after defer_cpu_sampling_checks(true).
torch::Tensor checked_for_sampling(const torch::Tensor& probs);
// Data-parallel ranks check their CPU draws deferred as well (train/driver.cpp): a throw in the
// middle of a gradient step would leave the other ranks waiting in its all-reduce.
void defer_cpu_sampling_checks(bool defer);
// NonFiniteLogits (and the flags cleared) when a deferred check saw a non-finite row since the
// last call; one host sync per device that sampled with a deferred check.
void throw_if_nonfinite_sampled();

// Categorical over bins in symlog space ("symlog_disc"). logits (..., nbins).
class DiscDist {
 public:
  // bins undefined: linspace(-20, 20, 255) on the logits' device.
  explicit DiscDist(torch::Tensor logits, torch::Tensor bins = {});
  // symexp of the expected bin: (...).
  torch::Tensor mean() const;
  torch::Tensor mode() const { return mean(); }
  // sum_k twohot(symlog(x))_k * log_softmax(logits)_k; x has the shape logits.shape[:-1].
  torch::Tensor log_prob(const torch::Tensor& x) const;
  const torch::Tensor& logits() const { return logits_; }
  const torch::Tensor& bins() const { return bins_; }

 private:
  torch::Tensor logits_, bins_;
};

// The one-hot of `index` (..., V) over probs' K classes, with the gradient of `probs` (..., V, K):
// the straight-through sample (forward value the one-hot, gradient that of p).
torch::Tensor straight_through_one_hot(const torch::Tensor& index, const torch::Tensor& probs);

// Independent one-hot categoricals over the second-to-last axis: logits (..., V, K).
// p = (1 - unimix) * softmax(logits) + unimix / K. log-probs, entropies and KL are summed
// over the V variables.
class OneHotDist {
 public:
  // with_log_probs false (unimix > 0 only): p alone, for a draw (sample() needs no log p; the
  // imagination draws 15 times per step); log_probs() and what uses it then throw.
  explicit OneHotDist(const torch::Tensor& logits, double unimix = 0.01, bool with_log_probs = true);
  const torch::Tensor& probs() const { return probs_; }          // (..., V, K)
  const torch::Tensor& log_probs() const;                         // (..., V, K) = log p
  // One-hot draw from p; forward value is the one-hot, gradient is that of p.
  torch::Tensor sample() const;
  // One-hot of argmax; gradient is that of the normalised log-probs.
  torch::Tensor mode() const;
  // log p of a one-hot value (..., V, K), summed over V -> (...).
  torch::Tensor log_prob(const torch::Tensor& onehot) const;
  torch::Tensor entropy() const;  // (...)

 private:
  torch::Tensor probs_, log_probs_;
};

// KL(p || q) summed over the V variables -> (...).
torch::Tensor kl_divergence(const OneHotDist& p, const OneHotDist& q);

// Bernoulli on logits (..., 1) (independent over the trailing axis, which is summed).
class BernoulliDist {
 public:
  explicit BernoulliDist(torch::Tensor logits) : logits_(std::move(logits)) {}
  torch::Tensor mean() const;  // sigmoid(logits), (..., 1)
  torch::Tensor mode() const;  // round(mean) with straight-through gradient of mean
  // x * (-softplus(-l)) + (1 - x) * (-softplus(l)), summed over the trailing axis -> (...).
  torch::Tensor log_prob(const torch::Tensor& x) const;
  const torch::Tensor& logits() const { return logits_; }

 private:
  torch::Tensor logits_;
};

// The actor's Normal (ActionHead "normal"): raw head output (..., 2A) split into (m, s);
// mean = tanh(m), std = (max_std - min_std) * sigmoid(s + 2) + min_std. Independent over A,
// no squashing of samples.
class ActorNormal {
 public:
  explicit ActorNormal(const torch::Tensor& raw, double min_std = 0.1, double max_std = 1.0);
  torch::Tensor rsample() const;  // mean + std * eps, eps ~ N(0, 1) from torch's generator
  torch::Tensor sample() const { return rsample(); }
  torch::Tensor mode() const { return mean_; }
  torch::Tensor log_prob(const torch::Tensor& x) const;  // summed over A -> (...)
  torch::Tensor entropy() const;                          // sum 0.5 ln(2 pi e std^2) -> (...)
  const torch::Tensor& mean() const { return mean_; }
  const torch::Tensor& stddev() const { return std_; }

 private:
  torch::Tensor mean_, std_;
};

}  // namespace hrssm::nn
