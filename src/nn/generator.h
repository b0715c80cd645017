// torch's default generator of a device, and its state saved and put back around work whose
// draws the run must not keep (building EMA copies, the dump's replayed steps, the TensorBoard
// Grad-CAM snapshot).
#pragma once

#include <torch/torch.h>

namespace hrssm::nn {

// CUDA's default generator for a CUDA device, else the CPU's (weights init, latent and action draws).
at::Generator default_generator(const torch::Device& device);

// The generator's state when made; restore() sets it back (as often as needed).
class GeneratorSnapshot {
 public:
  explicit GeneratorSnapshot(const torch::Device& device = torch::kCPU);
  void restore() const;

 private:
  mutable at::Generator gen_;
  torch::Tensor state_;
};

// A GeneratorSnapshot restored when the guard goes out of scope.
class GeneratorRestore {
 public:
  explicit GeneratorRestore(const torch::Device& device = torch::kCPU) : snapshot_(device) {}
  ~GeneratorRestore() { snapshot_.restore(); }
  GeneratorRestore(const GeneratorRestore&) = delete;
  GeneratorRestore& operator=(const GeneratorRestore&) = delete;

 private:
  GeneratorSnapshot snapshot_;
};

}  // namespace hrssm::nn
