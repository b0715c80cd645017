// The world models selectable by `--agent`: DreamerV3 and the HRSSM family (the paper's method
// and its ablations) are one world::WorldModel; an agent name sets its structural switches and
// which loss terms exist.
//
//   dreamerv3 (dreamer)   one RSSM on unmasked frames; KL + image (decoder) + reward + continue
//   dreamerv3-nodecoder   dreamerv3 without the decoder: KL + reward + continue
//   hrssm                 cube-masked online branch + EMA raw branch; KL + reward + continue
//                         + latent reconstruction (mbr) + bisimulation (simsr) (docs/spec.md §5)
//   hrssm-nomask          one RSSM on unmasked frames, no EMA branch, no latent reconstruction;
//                         bisimulation between its own posterior features (rows with gradient,
//                         columns detached) and priors
//   hrssm-nobisim         hrssm without the similarity term (the reference's --nosimsr; the same
//                         numbers as hrssm with simsr_scale 0)
//   hrssm-normpred        hrssm with reward/continue heads on l2-normalised features (paper
//                         appendix "Normalization for the predictors")
//   hrssm-altsim          hrssm with the appendix's alternative similarity loss: masked states
//                         on both sides of d, raw-branch priors on both sides of the target
#pragma once

#include <string>
#include <vector>

namespace hrssm::world {

enum class SimilarityPairs {
  kMaskedVsRaw,  // d(s^m_i, s_j): online rows vs EMA columns (the paper's and reference's loss)
  kMaskedBoth,   // d(s^m_i, s^m_j) vs target from raw priors on both sides (appendix alternative)
  kSingle,       // d(s_i, sg(s_j)) of one branch (no masking, no EMA branch)
};

struct Variant {
  std::string name = "hrssm";
  bool masking = true;     // the online encoder sees cube-masked frames
  bool ema_branch = true;  // EMA encoder + RSSM (+ projection) on unmasked frames
  // The optional loss terms; a term also needs a non-zero scale to be built.
  bool image = false;                 // decoder + image term (DreamerV3)
  bool latent_reconstruction = true;  // projection + mbr term
  bool similarity = true;             // simsr term
  SimilarityPairs pairs = SimilarityPairs::kMaskedVsRaw;
  bool normalized_heads = false;  // reward/continue heads read l2-normalised features

  // Whether the world model builds loss term `term` (world::loss_term_names()) at `scale`: an
  // optional term needs its switch above and a non-zero scale; every variant has the others.
  bool builds(const std::string& term, double scale) const;

  // Throws UsageError naming the agent and the known names.
  static Variant from_agent(const std::string& agent);
};

// Every name from_agent accepts ("dreamer" is an alias of "dreamerv3").
const std::vector<std::string>& world_model_agent_names();

}  // namespace hrssm::world
