// Exact Rng state as JSON, for checkpoints and the replay index (the cached normal spare is
// stored bit for bit, so a restored stream continues exactly).
#pragma once

#include <nlohmann/json.hpp>

#include "common/rng.h"

namespace hrssm {

nlohmann::json rng_to_json(const Rng& rng);
// UsageError naming the field when `j` is not a state rng_to_json wrote (a damaged file).
void rng_from_json(const nlohmann::json& j, Rng& rng);

}  // namespace hrssm
