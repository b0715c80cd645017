// Autocast of the CUDA forward passes to float16 or bfloat16 (config precision 16 or bf16;
// dreamerv3-torch's torch.cuda.amp.autocast). LibTorch 2.4 deprecated the CUDA-only calls
// (is_enabled, get_autocast_gpu_dtype, ...) for device-type forms that 1.13 lacks: both are
// behind one check.
#pragma once

#include <ATen/autocast_mode.h>
#include <torch/version.h>

#include <string>

namespace hrssm::nn {

// The config's `precision`: "32" (float32 throughout), "16" (float16 forward passes with a
// dynamic loss scale, nn/grad_scaler.h) or "bf16" (bfloat16 forward passes, no loss scale: its
// exponent range is float32's).
enum class Precision { kFloat32, kFloat16, kBFloat16 };

// The Precision a config value names; UsageError for any other value.
Precision parse_precision(const std::string& value);

#if TORCH_VERSION_MAJOR > 2 || (TORCH_VERSION_MAJOR == 2 && TORCH_VERSION_MINOR >= 4)
#define HRSSM_AUTOCAST_DEVICE_TYPE_API 1
#endif

namespace autocast_cuda {
#ifdef HRSSM_AUTOCAST_DEVICE_TYPE_API
inline bool enabled() { return at::autocast::is_autocast_enabled(at::DeviceType::CUDA); }
inline void set_enabled(bool on) { at::autocast::set_autocast_enabled(at::DeviceType::CUDA, on); }
inline at::ScalarType dtype() { return at::autocast::get_autocast_dtype(at::DeviceType::CUDA); }
inline void set_dtype(at::ScalarType t) { at::autocast::set_autocast_dtype(at::DeviceType::CUDA, t); }
#else
inline bool enabled() { return at::autocast::is_enabled(); }
inline void set_enabled(bool on) { at::autocast::set_enabled(on); }
inline at::ScalarType dtype() { return at::autocast::get_autocast_gpu_dtype(); }
inline void set_dtype(at::ScalarType t) { at::autocast::set_autocast_gpu_dtype(t); }
#endif
}  // namespace autocast_cuda

// While alive, CUDA ops autocast to float16 (kFloat16) or bfloat16 (kBFloat16); restores the
// previous state. With kFloat32 the guard does nothing.
class Autocast {
 public:
  explicit Autocast(Precision precision) : enabled_(precision != Precision::kFloat32) {
    if (!enabled_) return;
    was_enabled_ = autocast_cuda::enabled();
    was_dtype_ = autocast_cuda::dtype();
    autocast_cuda::set_dtype(precision == Precision::kBFloat16 ? at::kBFloat16 : at::kHalf);
    autocast_cuda::set_enabled(true);
    at::autocast::increment_nesting();
  }
  ~Autocast() {
    if (!enabled_) return;
    // The cast-weight cache lives as long as the outermost autocast region, as in PyTorch.
    if (at::autocast::decrement_nesting() == 0) at::autocast::clear_cache();
    autocast_cuda::set_enabled(was_enabled_);
    autocast_cuda::set_dtype(was_dtype_);
  }
  Autocast(const Autocast&) = delete;
  Autocast& operator=(const Autocast&) = delete;

 private:
  bool enabled_;
  bool was_enabled_ = false;
  at::ScalarType was_dtype_ = at::kHalf;
};

}  // namespace hrssm::nn
