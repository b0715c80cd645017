// An in-memory copy of what a gradient step changes (every parameter and buffer of the
// checkpoint's modules, every Adam moment and step count), taken before the step, so that the
// step that breaks the model can be undone and the state from before it saved. The copies are
// allocated once and refilled in place: a capture is one memory copy of the model and its
// optimiser state (bench/step_snapshot.cpp measures it against the step).
#pragma once

#include <torch/torch.h>

#include <cstdint>
#include <map>
#include <type_traits>
#include <vector>

#include "train/checkpoint.h"

namespace hrssm::train {

class StepSnapshot {
 public:
  // Copies the current state of `parts` (the same parts at every call).
  void capture(const CheckpointParts& parts);
  // Writes the captured state back into `parts`; Adam states the optimisers gained since the
  // capture (their first step) are dropped. std::logic_error when nothing was captured.
  void restore(const CheckpointParts& parts) const;
  bool captured() const { return captured_; }
  // Bytes of tensor data the snapshot holds.
  int64_t bytes() const;

 private:
  using StateKey = std::decay_t<decltype(std::declval<torch::optim::Optimizer&>().state())>::key_type;
  struct AdamCopy {
    int64_t step = 0;
    torch::Tensor exp_avg, exp_avg_sq, max_exp_avg_sq;
  };
  std::vector<torch::Tensor> tensors_;              // parameters then buffers, module by module
  std::vector<std::map<StateKey, AdamCopy>> adam_;  // per optimiser
  bool captured_ = false;
};

// The counters a snapshot is taken with (what the saved state reports).
struct SnapshotCounters {
  int64_t gradient_steps = 0, behavior_updates = 0, frames = 0;
};

// The state before the last gradient step that changed the model, kept across steps that
// changed nothing (skipped whole for a NaN or Inf loss): two snapshots, one of which is the state
// before the step in progress. A capture is made before each step except right after a skipped
// one (the spare copy then still holds the state of now).
class LastGoodState {
 public:
  struct Saved {
    StepSnapshot state;
    SnapshotCounters counters;
  };
  // Before a step.
  void before_step(const CheckpointParts& parts, const SnapshotCounters& now);
  // After it: whether it changed the model (false: it was skipped whole).
  void after_step(bool changed);
  // What to go back to when the model is found broken: the state before the last step that
  // changed the model, also when the step in progress broke midway (the weights it started
  // from may be what broke it: finite, yet its forward pass gave NaN); the state before the
  // step in progress when no earlier step changed the model. nullptr when no step began.
  const Saved* last_good() const;

 private:
  int pending() const { return committed_ == 0 ? 1 : 0; }
  Saved slots_[2];
  int committed_ = -1;            // the slot of the state before the last change; -1: none
  bool pending_is_now_ = false;   // the other slot holds the state of now
  bool in_step_ = false;
};

}  // namespace hrssm::train
