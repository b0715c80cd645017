#include "world/hrssm_variant.h"

#include <algorithm>

#include "common/error.h"

namespace hrssm::world {

const std::vector<std::string>& hrssm_agent_names() {
  static const std::vector<std::string> names = {"hrssm",          "hrssm-nomask",  "hrssm-nobisim",
                                                 "hrssm-normpred", "hrssm-altsim", "dreamerv3-nodecoder"};
  return names;
}

bool is_hrssm_agent(const std::string& agent) {
  const auto& names = hrssm_agent_names();
  return std::find(names.begin(), names.end(), agent) != names.end();
}

HrssmVariant HrssmVariant::from_agent(const std::string& agent) {
  HrssmVariant v;
  v.name = agent;
  if (agent == "hrssm") return v;
  if (agent == "hrssm-nobisim") {
    v.similarity = false;
  } else if (agent == "hrssm-normpred") {
    v.normalized_heads = true;
  } else if (agent == "hrssm-altsim") {
    v.pairs = SimilarityPairs::kMaskedBoth;
  } else if (agent == "hrssm-nomask") {
    v.masking = false;
    v.ema_branch = false;
    v.latent_reconstruction = false;
    v.pairs = SimilarityPairs::kSingle;
  } else if (agent == "dreamerv3-nodecoder") {
    v.masking = false;
    v.ema_branch = false;
    v.latent_reconstruction = false;
    v.similarity = false;
  } else {
    std::string known;
    for (const auto& n : hrssm_agent_names()) known += (known.empty() ? "" : ", ") + n;
    throw UsageError("unknown HRSSM-family agent '" + agent + "' (known: " + known + ", and dreamerv3)");
  }
  return v;
}

void HrssmVariant::validate() const {
  if (latent_reconstruction && !ema_branch)
    throw UsageError("agent " + name + ": latent reconstruction needs the EMA raw branch");
  if (similarity && pairs != SimilarityPairs::kSingle && !ema_branch)
    throw UsageError("agent " + name + ": this similarity loss needs the EMA raw branch");
}

}  // namespace hrssm::world
