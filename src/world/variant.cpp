#include "world/variant.h"

#include <utility>

#include "common/error.h"
#include "common/join.h"

namespace hrssm::world {
namespace {

// One RSSM on unmasked frames, KL + reward + continue: what every single-branch agent starts from.
Variant single_branch() {
  Variant v;
  v.masking = false;
  v.ema_branch = false;
  v.latent_reconstruction = false;
  v.similarity = false;
  return v;
}

// `base` with one change.
template <typename Edit>
Variant with(Variant base, Edit edit) {
  edit(base);
  return base;
}

// Every agent name and its world model (Variant's defaults are hrssm's); `name` is set on lookup.
const std::vector<std::pair<std::string, Variant>>& variants() {
  static const std::vector<std::pair<std::string, Variant>> table = {
      {"dreamerv3", with(single_branch(), [](Variant& v) { v.image = true; })},
      {"dreamer", with(single_branch(), [](Variant& v) { v.image = true; })},
      {"hrssm", Variant{}},
      {"hrssm-nomask", with(single_branch(),
                            [](Variant& v) {
                              v.similarity = true;
                              v.pairs = SimilarityPairs::kSingle;
                            })},
      {"hrssm-nobisim", with(Variant{}, [](Variant& v) { v.similarity = false; })},
      {"hrssm-normpred", with(Variant{}, [](Variant& v) { v.normalized_heads = true; })},
      {"hrssm-altsim", with(Variant{}, [](Variant& v) { v.pairs = SimilarityPairs::kMaskedBoth; })},
      {"dreamerv3-nodecoder", single_branch()},
  };
  return table;
}

// The optional loss terms and the switch each one needs.
const std::vector<std::pair<std::string, bool Variant::*>> kOptionalTerms = {
    {"image", &Variant::image}, {"mbr", &Variant::latent_reconstruction}, {"simsr", &Variant::similarity}};

}  // namespace

const std::vector<std::string>& world_model_agent_names() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> out;
    for (const auto& entry : variants()) out.push_back(entry.first);
    return out;
  }();
  return names;
}

bool Variant::builds(const std::string& term, double scale) const {
  for (const auto& [name, has] : kOptionalTerms)
    if (name == term) return this->*has && scale != 0.0;
  return true;
}

Variant Variant::from_agent(const std::string& agent) {
  for (const auto& [name, variant] : variants()) {
    if (name != agent) continue;
    Variant v = variant;
    v.name = agent;
    return v;
  }
  throw UsageError("unknown agent '" + agent + "'; known agents: " + join(world_model_agent_names()));
}

}  // namespace hrssm::world
