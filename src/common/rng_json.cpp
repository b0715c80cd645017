#include "common/rng_json.h"

#include <cstring>

#include "common/error.h"
#include "common/json_int.h"

namespace hrssm {
namespace {

// The state comes from files a disk may damage (checkpoints, replay indexes): every field is
// checked, since nlohmann's get<uint64_t>() of a float is an unchecked cast (found by fuzzing).
const nlohmann::json& field(const nlohmann::json& j, const char* key) {
  if (!j.is_object() || !j.contains(key)) throw UsageError(std::string("RNG state lacks '") + key + "'");
  return j.at(key);
}

uint64_t word(const nlohmann::json& v, const char* key) {
  const std::optional<uint64_t> x = json_to_uint64(v);
  if (!x) throw UsageError(std::string("RNG state: '") + key + "' is not an unsigned 64-bit integer");
  return *x;
}

}  // namespace

nlohmann::json rng_to_json(const Rng& rng) {
  const Rng::State st = rng.state();
  uint64_t spare_bits;
  std::memcpy(&spare_bits, &st.spare, sizeof spare_bits);
  return {{"s", st.s}, {"seed", st.seed}, {"has_spare", st.has_spare}, {"spare_bits", spare_bits}};
}

void rng_from_json(const nlohmann::json& j, Rng& rng) {
  Rng::State st;
  const nlohmann::json& s = field(j, "s");
  if (!s.is_array() || s.size() != st.s.size()) throw UsageError("RNG state: 's' is not an array of 4 words");
  for (size_t i = 0; i < st.s.size(); ++i) st.s[i] = word(s[i], "s");
  st.seed = word(field(j, "seed"), "seed");
  const nlohmann::json& has_spare = field(j, "has_spare");
  if (!has_spare.is_boolean()) throw UsageError("RNG state: 'has_spare' is not true or false");
  st.has_spare = has_spare.get<bool>();
  const uint64_t bits = word(field(j, "spare_bits"), "spare_bits");
  std::memcpy(&st.spare, &bits, sizeof bits);
  rng.set_state(st);
}

}  // namespace hrssm
