#include "common/rng_json.h"

#include <cstring>

namespace hrssm {

nlohmann::json rng_to_json(const Rng& rng) {
  const Rng::State st = rng.state();
  uint64_t spare_bits;
  std::memcpy(&spare_bits, &st.spare, sizeof spare_bits);
  return {{"s", st.s}, {"seed", st.seed}, {"has_spare", st.has_spare}, {"spare_bits", spare_bits}};
}

void rng_from_json(const nlohmann::json& j, Rng& rng) {
  Rng::State st;
  st.s = j.at("s").get<std::array<uint64_t, 4>>();
  st.seed = j.at("seed").get<uint64_t>();
  st.has_spare = j.at("has_spare").get<bool>();
  const uint64_t bits = j.at("spare_bits").get<uint64_t>();
  std::memcpy(&st.spare, &bits, sizeof bits);
  rng.set_state(st);
}

}  // namespace hrssm
