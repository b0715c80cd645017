#include "world/types.h"

#include "common/error.h"
#include "common/rng.h"

namespace hrssm::world {
namespace {

template <typename F>
State map_fields(const State& s, F&& f) {
  return State{f(s.stoch), f(s.deter), f(s.logit)};
}

}  // namespace

State State::select(int64_t dim, int64_t i) const {
  return map_fields(*this, [&](const torch::Tensor& t) { return t.select(dim, i); });
}

State State::index_rows(const torch::Tensor& rows) const {
  return map_fields(*this, [&](const torch::Tensor& t) { return t.index_select(0, rows); });
}

State State::detach() const {
  return map_fields(*this, [](const torch::Tensor& t) { return t.detach(); });
}

State State::flatten_batch(int64_t end_dim) const {
  return map_fields(*this, [&](const torch::Tensor& t) { return t.flatten(0, end_dim); });
}

State State::unflatten_batch(at::IntArrayRef sizes) const {
  return map_fields(*this, [&](const torch::Tensor& t) {
    std::vector<int64_t> shape(sizes.begin(), sizes.end());
    shape.insert(shape.end(), t.sizes().begin() + 1, t.sizes().end());
    return t.reshape(shape);
  });
}

State State::stack(const std::vector<State>& states, int64_t dim) {
  std::vector<torch::Tensor> stoch, deter, logit;
  stoch.reserve(states.size());
  deter.reserve(states.size());
  logit.reserve(states.size());
  for (const auto& s : states) {
    stoch.push_back(s.stoch);
    deter.push_back(s.deter);
    logit.push_back(s.logit);
  }
  return State{torch::stack(stoch, dim), torch::stack(deter, dim), torch::stack(logit, dim)};
}

torch::Tensor feat(const State& state) {
  return torch::cat({state.stoch.flatten(-2, -1), state.deter}, -1);
}

torch::Tensor preprocess_image(const torch::Tensor& image_uint8, const torch::Device& device) {
  if (image_uint8.scalar_type() != torch::kUInt8) {
    throw UsageError("preprocess_image: expected a uint8 image tensor, got " +
                     std::string(c10::toString(image_uint8.scalar_type())));
  }
  // Move the compact uint8 tensor first, convert on the device.
  return image_uint8.to(device).to(torch::kFloat32) / 255.0 - 0.5;
}

ModelInput preprocess(const Batch& batch, const torch::Device& device) {
  ModelInput in;
  in.image = preprocess_image(batch.image, device);
  in.action = batch.action.to(device, torch::kFloat32);
  in.reward = batch.reward.to(device, torch::kFloat32);
  in.cont = 1.0 - batch.is_terminal.to(device, torch::kFloat32);
  in.is_first = batch.is_first.to(device, torch::kBool);
  return in;
}

Batch synthetic_batch(int64_t B, int64_t T, int64_t A, int64_t size, uint64_t seed) {
  Rng rng = Rng(seed).fork("dump_batch");
  std::vector<uint8_t> pixels(static_cast<size_t>(B * T * size * size * 3));
  for (auto& p : pixels) p = static_cast<uint8_t>(rng.randint(256));
  std::vector<float> actions(static_cast<size_t>(B * T * A)), rewards(static_cast<size_t>(B * T));
  for (auto& a : actions) a = static_cast<float>(rng.uniform(-1.5, 1.5));
  for (auto& r : rewards) r = static_cast<float>(rng.uniform(0.0, 2.0));
  Batch b;
  b.image = torch::from_blob(pixels.data(), {B, T, size, size, 3}, torch::kUInt8).clone();
  b.action = torch::from_blob(actions.data(), {B, T, A}, torch::kFloat32).clone();
  b.reward = torch::from_blob(rewards.data(), {B, T}, torch::kFloat32).clone();
  b.is_first = torch::zeros({B, T}, torch::kBool);
  b.is_first.select(1, 0).fill_(true);
  if (B > 1 && T > 2) b.is_first[1][T / 2] = true;
  b.action.masked_fill_(b.is_first.unsqueeze(-1), 0.0);
  b.reward.masked_fill_(b.is_first, 0.0);
  b.is_terminal = torch::zeros({B, T}, torch::kBool);
  return b;
}

}  // namespace hrssm::world
