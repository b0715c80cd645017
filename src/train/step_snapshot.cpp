#include "train/step_snapshot.h"

#include <cstring>
#include <stdexcept>
#include <utility>

namespace hrssm::train {
namespace {

// Every parameter and (defined) buffer of the parts' modules, in a fixed order.
std::vector<torch::Tensor> live_tensors(const CheckpointParts& parts) {
  std::vector<torch::Tensor> out;
  for (const auto& named : parts.modules) {
    for (const auto& p : named.second->parameters(/*recurse=*/true)) out.push_back(p);
    for (const auto& b : named.second->buffers(/*recurse=*/true))
      if (b.defined()) out.push_back(b);
  }
  return out;
}

// dst = src for tensors of the same shape, type and device. On the CPU one memcpy: copy_ of each
// of hundreds of tensors opens an OpenMP region per tensor, which costs milliseconds each on busy cores.
void copy_same(torch::Tensor& dst, const torch::Tensor& src) {
  if (dst.device().is_cpu() && dst.is_contiguous() && src.is_contiguous())
    std::memcpy(dst.data_ptr(), src.data_ptr(), static_cast<size_t>(src.numel()) * src.element_size());
  else
    dst.copy_(src);
}

// dst = a copy of src, in dst's memory when it already has src's shape, type and device.
void copy_into(torch::Tensor& dst, const torch::Tensor& src) {
  if (!src.defined()) {
    dst = torch::Tensor();
  } else if (dst.defined() && dst.sizes() == src.sizes() && dst.dtype() == src.dtype() &&
             dst.device() == src.device()) {
    copy_same(dst, src);
  } else {
    dst = src.detach().clone();
  }
}

// live = saved, in live's memory where it has one.
void copy_back(torch::Tensor& live, const torch::Tensor& saved) {
  if (!saved.defined()) {
    live = torch::Tensor();
  } else if (live.defined()) {
    copy_same(live, saved);
  } else {
    live = saved.clone();
  }
}

torch::optim::AdamParamState& adam_state(torch::optim::OptimizerParamState& state) {
  auto* adam = dynamic_cast<torch::optim::AdamParamState*>(&state);
  if (!adam) throw std::logic_error("StepSnapshot: only Adam states can be copied");
  return *adam;
}

}  // namespace

void StepSnapshot::capture(const CheckpointParts& parts) {
  torch::NoGradGuard no_grad;
  const std::vector<torch::Tensor> live = live_tensors(parts);
  tensors_.resize(live.size());
  for (size_t i = 0; i < live.size(); ++i) copy_into(tensors_[i], live[i]);
  adam_.resize(parts.optimizers.size());
  for (size_t k = 0; k < parts.optimizers.size(); ++k) {
    auto& state = parts.optimizers[k].second->state();
    auto& copies = adam_[k];
    for (auto it = copies.begin(); it != copies.end();) it = state.count(it->first) ? std::next(it) : copies.erase(it);
    for (auto& [key, entry] : state) {
      const torch::optim::AdamParamState& adam = adam_state(*entry);
      AdamCopy& c = copies[key];
      c.step = adam.step();
      copy_into(c.exp_avg, adam.exp_avg());
      copy_into(c.exp_avg_sq, adam.exp_avg_sq());
      copy_into(c.max_exp_avg_sq, adam.max_exp_avg_sq());
    }
  }
  captured_ = true;
}

void StepSnapshot::restore(const CheckpointParts& parts) const {
  if (!captured_) throw std::logic_error("StepSnapshot: restore before any capture");
  torch::NoGradGuard no_grad;
  std::vector<torch::Tensor> live = live_tensors(parts);
  if (live.size() != tensors_.size() || parts.optimizers.size() != adam_.size())
    throw std::logic_error("StepSnapshot: the parts are not those captured");
  for (size_t i = 0; i < live.size(); ++i) copy_same(live[i], tensors_[i]);
  for (size_t k = 0; k < adam_.size(); ++k) {
    auto& state = parts.optimizers[k].second->state();
    const auto& copies = adam_[k];
    std::vector<StateKey> gained;
    for (const auto& entry : state)
      if (!copies.count(entry.first)) gained.push_back(entry.first);
    for (const auto& key : gained) state.erase(key);
    for (const auto& [key, c] : copies) {
      auto& entry = state[key];
      if (!entry) entry = std::make_unique<torch::optim::AdamParamState>();
      torch::optim::AdamParamState& adam = adam_state(*entry);
      adam.step(c.step);
      copy_back(adam.exp_avg(), c.exp_avg);
      copy_back(adam.exp_avg_sq(), c.exp_avg_sq);
      copy_back(adam.max_exp_avg_sq(), c.max_exp_avg_sq);
    }
  }
}

int64_t StepSnapshot::bytes() const {
  int64_t n = 0;
  const auto add = [&n](const torch::Tensor& t) {
    if (t.defined()) n += static_cast<int64_t>(t.numel() * t.element_size());
  };
  for (const auto& t : tensors_) add(t);
  for (const auto& copies : adam_)
    for (const auto& entry : copies) {
      add(entry.second.exp_avg);
      add(entry.second.exp_avg_sq);
      add(entry.second.max_exp_avg_sq);
    }
  return n;
}

void LastGoodState::before_step(const CheckpointParts& parts, const SnapshotCounters& now) {
  in_step_ = true;
  slots_[pending()].counters = now;  // skipped steps still count: the same state, later counters
  if (pending_is_now_) return;
  slots_[pending()].state.capture(parts);
  pending_is_now_ = true;
}

void LastGoodState::after_step(bool changed) {
  in_step_ = false;
  if (!changed) return;
  committed_ = pending();
  pending_is_now_ = false;
}

const LastGoodState::Saved* LastGoodState::last_good() const {
  if (committed_ >= 0) return &slots_[committed_];
  return in_step_ ? &slots_[pending()] : nullptr;
}

}  // namespace hrssm::train
