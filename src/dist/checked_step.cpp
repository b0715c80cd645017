#include "dist/checked_step.h"

#include "nn/grad.h"

namespace hrssm::dist {

CheckedGradient check_gradient(const torch::Tensor& loss, const std::vector<torch::Tensor>& params, double clip,
                               nn::GradScaler& scaler, GradAverager* sync,
                               std::map<std::string, torch::Tensor>& metrics, const std::string& prefix) {
  const torch::Tensor checked_loss = sync ? sync->average(loss) : loss;
  scaler.unscale(params);
  CheckedGradient out;
  out.norm = nn::clip_grad_norm(params, clip);
  const std::vector<bool> finite = nn::finite_each({checked_loss, out.norm});
  const double scale = scaler.value();
  out.verdict = scaler.decide(finite[0], finite[1]);
  if (scaler.enabled()) {
    const auto options = torch::dtype(torch::kFloat32).device(loss.device());
    metrics[prefix + "_loss_scale"] = torch::full({}, scale, options);
    metrics[prefix + "_overflow"] = torch::full({}, out.verdict == nn::StepVerdict::kOverflow ? 1.0 : 0.0, options);
  }
  return out;
}

}  // namespace hrssm::dist
