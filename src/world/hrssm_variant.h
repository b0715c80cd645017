// The HRSSM agent family selectable by `--agent` (the paper's method and its ablations).
//
//   hrssm                 cube-masked online branch + EMA raw branch, KL + reward + continue
//                         + latent reconstruction + bisimulation (docs/spec.md §5)
//   hrssm-nomask          one RSSM on unmasked frames, no EMA branch, no latent reconstruction;
//                         bisimulation between its own posterior features (rows with gradient,
//                         columns detached) and priors
//   hrssm-nobisim         hrssm without the similarity loss (the reference's --nosimsr)
//   hrssm-normpred        hrssm with reward/continue heads on l2-normalised features (paper
//                         appendix "Normalization for the predictors")
//   hrssm-altsim          hrssm with the appendix's alternative similarity loss: masked states
//                         on both sides of d, raw-branch priors on both sides of the target
//   dreamerv3-nodecoder   one RSSM, KL + reward + continue only (DreamerV3 with the decoder
//                         removed)
// `dreamerv3` (with decoder) is world::DreamerWorldModel, not part of this family.
#pragma once

#include <string>
#include <vector>

namespace hrssm::world {

enum class SimilarityPairs {
  kMaskedVsRaw,  // d(s^m_i, s_j): online rows vs EMA columns (the paper's and reference's loss)
  kMaskedBoth,   // d(s^m_i, s^m_j) vs target from raw priors on both sides (appendix alternative)
  kSingle,       // d(s_i, sg(s_j)) of one branch (no masking, no EMA branch)
};

struct HrssmVariant {
  std::string name = "hrssm";
  bool masking = true;          // the online encoder sees cube-masked frames
  bool ema_branch = true;       // EMA encoder + RSSM + projection on unmasked frames
  bool latent_reconstruction = true;
  bool similarity = true;
  SimilarityPairs pairs = SimilarityPairs::kMaskedVsRaw;
  bool normalized_heads = false;  // reward/continue heads read l2-normalised features

  // Throws UsageError naming the agent and the known names.
  static HrssmVariant from_agent(const std::string& agent);
  // Throws UsageError when switches contradict (e.g. latent reconstruction without EMA branch).
  void validate() const;
};

// Every name from_agent accepts.
const std::vector<std::string>& hrssm_agent_names();
bool is_hrssm_agent(const std::string& agent);

}  // namespace hrssm::world
