#include "world/bisim.h"

#include "common/error.h"
#include "nn/matmul.h"

namespace hrssm::world {
namespace {

namespace F = torch::nn::functional;

// torch.nn.functional.normalize with its default eps 1e-12.
torch::Tensor unit(const torch::Tensor& v) {
  return F::normalize(v, F::NormalizeFuncOptions().p(2).dim(-1).eps(1e-12));
}

// (B, T, ...) -> time steps [begin, begin + len) flattened to (B * len, ...).
torch::Tensor rows(const torch::Tensor& v, int64_t begin, int64_t len) {
  return v.narrow(1, begin, len).flatten(0, 1);
}

}  // namespace

void visit(fields::Visitor& v, BisimOptions& o) {
  v.block("hrssm");
  HRSSM_FIELD(v, o, simsr_discount);
  HRSSM_FIELD(v, o, simsr_reward_next);
  HRSSM_FIELD(v, o, simsr_skip_boundaries);
}

BisimOptions::BisimOptions() { fields::load_defaults(*this); }

torch::Tensor cosine_distance_matrix(const torch::Tensor& a, const torch::Tensor& b) {
  const torch::Tensor ua = unit(a), ub = unit(b);
  nn::count_product_flops(2 * ua.numel() * ub.size(0), ua, ub);
  return 1.0 - torch::matmul(ua, ub.t());
}

BisimTerms bisim_loss(const torch::Tensor& x, const torch::Tensor& y, const torch::Tensor& x_next,
                      const torch::Tensor& y_next, const torch::Tensor& reward,
                      const torch::Tensor& is_first, const BisimOptions& options) {
  const int64_t steps = x.size(1);
  if (steps < 2) throw UsageError("bisimulation loss: needs sequences of at least 2 steps, got " + std::to_string(steps));
  const int64_t len = steps - 1;
  BisimTerms out;
  out.distance = cosine_distance_matrix(rows(x, 0, len), rows(y, 0, len));
  {
    torch::NoGradGuard no_grad;
    out.next_distance = cosine_distance_matrix(rows(x_next, 1, len), rows(y_next, 1, len));
    torch::Tensor r = rows(reward, options.simsr_reward_next ? 1 : 0, len);
    if (options.simsr_reward_scale != 1.0) r = r * options.simsr_reward_scale;
    out.reward_distance = (r.unsqueeze(1) - r.unsqueeze(0)).abs();
    out.target = out.reward_distance + options.simsr_discount * out.next_distance;
  }
  if (!options.simsr_skip_boundaries) {
    out.loss = torch::huber_loss(out.distance, out.target, at::Reduction::Mean, 1.0);
    return out;
  }
  // A row whose next step starts a new episode has no valid "next state": drop its pairs.
  const torch::Tensor valid = (~rows(is_first.to(torch::kBool), 1, len)).to(out.distance.scalar_type());
  const torch::Tensor weight = valid.unsqueeze(1) * valid.unsqueeze(0);
  const torch::Tensor huber = torch::huber_loss(out.distance, out.target, at::Reduction::None, 1.0);
  out.loss = (huber * weight).sum() / weight.sum().clamp_min(1.0);
  return out;
}

}  // namespace hrssm::world
