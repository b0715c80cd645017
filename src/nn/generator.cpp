#include "nn/generator.h"

#include <mutex>

namespace hrssm::nn {

at::Generator default_generator(const torch::Device& device) {
  return at::globalContext().defaultGenerator(device.is_cuda() ? device : torch::Device(torch::kCPU));
}

GeneratorSnapshot::GeneratorSnapshot(const torch::Device& device) : gen_(default_generator(device)) {
  std::lock_guard<std::mutex> lock(gen_.mutex());
  state_ = gen_.get_state();
}

void GeneratorSnapshot::restore() const {
  std::lock_guard<std::mutex> lock(gen_.mutex());
  gen_.set_state(state_);
}

}  // namespace hrssm::nn
