// float16 autocast of the CUDA forward passes (config precision 16, DreamerV3's
// torch.cuda.amp.autocast). Uses only the at::autocast calls LibTorch 1.13 and 2.x share.
#pragma once

#include <ATen/autocast_mode.h>

namespace hrssm::nn {

// While alive and `enabled`, CUDA ops autocast to float16; restores the previous state. A
// disabled guard does nothing (precision 32).
class Autocast {
 public:
  explicit Autocast(bool enabled) : enabled_(enabled) {
    if (!enabled_) return;
    was_enabled_ = at::autocast::is_enabled();
    was_dtype_ = at::autocast::get_autocast_gpu_dtype();
    at::autocast::set_autocast_gpu_dtype(at::kHalf);
    at::autocast::set_enabled(true);
    at::autocast::increment_nesting();
  }
  ~Autocast() {
    if (!enabled_) return;
    // The cast-weight cache lives as long as the outermost autocast region, as in PyTorch.
    if (at::autocast::decrement_nesting() == 0) at::autocast::clear_cache();
    at::autocast::set_enabled(was_enabled_);
    at::autocast::set_autocast_gpu_dtype(was_dtype_);
  }
  Autocast(const Autocast&) = delete;
  Autocast& operator=(const Autocast&) = delete;

 private:
  bool enabled_;
  bool was_enabled_ = false;
  at::ScalarType was_dtype_ = at::kHalf;
};

}  // namespace hrssm::nn
