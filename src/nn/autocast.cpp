#include "nn/autocast.h"

#include "common/error.h"

namespace hrssm::nn {

Precision parse_precision(const std::string& value) {
  if (value == "32") return Precision::kFloat32;
  if (value == "16") return Precision::kFloat16;
  if (value == "bf16") return Precision::kBFloat16;
  throw UsageError("config precision must be 32, 16 or bf16, got '" + value + "'");
}

}  // namespace hrssm::nn
