#include "world/variant.h"

#include <utility>

#include "common/error.h"

namespace hrssm::world {

const std::vector<std::string>& world_model_agent_names() {
  static const std::vector<std::string> names = {
      "dreamerv3",      "dreamer",        "hrssm",        "hrssm-nomask",
      "hrssm-nobisim",  "hrssm-normpred", "hrssm-altsim", "dreamerv3-nodecoder"};
  return names;
}

namespace {

// One RSSM on unmasked frames, KL + reward + continue: what every single-branch agent starts from.
Variant single_branch(const std::string& name) {
  Variant v;
  v.name = name;
  v.masking = false;
  v.ema_branch = false;
  v.latent_reconstruction = false;
  v.similarity = false;
  return v;
}

// The optional loss terms and the switch each one needs.
const std::vector<std::pair<std::string, bool Variant::*>> kOptionalTerms = {
    {"image", &Variant::image}, {"mbr", &Variant::latent_reconstruction}, {"simsr", &Variant::similarity}};

}  // namespace

bool Variant::builds(const std::string& term, double scale) const {
  for (const auto& [name, has] : kOptionalTerms)
    if (name == term) return this->*has && scale != 0.0;
  return true;
}

Variant Variant::from_agent(const std::string& agent) {
  Variant v;
  v.name = agent;
  if (agent == "hrssm") return v;
  if (agent == "hrssm-nobisim") {
    v.similarity = false;
  } else if (agent == "hrssm-normpred") {
    v.normalized_heads = true;
  } else if (agent == "hrssm-altsim") {
    v.pairs = SimilarityPairs::kMaskedBoth;
  } else if (agent == "hrssm-nomask") {
    v = single_branch(agent);
    v.similarity = true;
    v.pairs = SimilarityPairs::kSingle;
  } else if (agent == "dreamerv3-nodecoder") {
    v = single_branch(agent);
  } else if (agent == "dreamerv3" || agent == "dreamer") {
    v = single_branch(agent);
    v.image = true;
  } else {
    std::string known;
    for (const auto& n : world_model_agent_names()) known += (known.empty() ? "" : ", ") + n;
    throw UsageError("unknown agent '" + agent + "'; known agents: " + known);
  }
  return v;
}

}  // namespace hrssm::world
