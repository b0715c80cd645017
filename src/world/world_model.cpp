#include "world/world_model.h"

#include <algorithm>

#include "common/error.h"
#include "common/join.h"
#include "dist/checked_step.h"
#include "nn/autocast.h"
#include "nn/bf16_product.h"
#include "nn/generator.h"
#include "nn/grad.h"
#include "nn/init.h"
#include "world/hrssm_losses.h"
#include "world/param_count.h"

namespace hrssm::world {

const std::vector<std::string>& loss_term_names() {
  static const std::vector<std::string> names = {"dyn", "rep", "image", "reward", "cont", "mbr", "simsr"};
  return names;
}

WorldModelOptions WorldModelOptions::paper(int64_t action_dim, const std::string& agent) {
  WorldModelOptions o;
  o.variant = Variant::from_agent(agent);
  o.rssm.action_dim = action_dim;
  return o;
}

WorldModelOptions WorldModelOptions::small(int64_t action_dim, int64_t image_size, const std::string& agent) {
  WorldModelOptions o = paper(action_dim, agent);
  o.encoder.image_size = image_size;
  o.encoder.depth = 8;
  o.decoder.depth = 8;
  o.rssm.stoch = 8;
  o.rssm.classes = 8;
  o.rssm.deter = 64;
  o.rssm.hidden = 64;
  o.heads.units = 64;
  o.heads.layers = 2;
  o.projection_dim = 8;
  return o;
}

namespace {

const std::vector<std::string> kGradHeadNames = {"decoder", "reward", "cont"};

// The scales name exactly the model's loss terms, as DreamerV3 asserts of its losses and scales.
void check_scale_names(const LossScales& scales) {
  std::vector<std::string> have;
  for (const auto& entry : scales) have.push_back(entry.first);
  std::vector<std::string> want = loss_term_names();
  std::sort(want.begin(), want.end());
  if (have != want)
    throw UsageError("loss scales name [" + join(have) + "], the loss terms are [" + join(want) + "]");
}

void validate(const WorldModelOptions& o) {
  const Variant& v = o.variant;
  check_scale_names(o.loss_scales);
  for (const auto& head : o.grad_heads)
    if (std::find(kGradHeadNames.begin(), kGradHeadNames.end(), head) == kGradHeadNames.end())
      throw UsageError("config grad_heads: unknown head '" + head + "' (known: decoder, reward, cont)");
  // Autocast is CUDA's (nn/autocast.h); on the CPU, bf16 is the products' (nn/bf16_product.h).
  const nn::Precision precision = nn::parse_precision(o.precision);
  if (precision == nn::Precision::kFloat16 && !o.device.is_cuda())
    throw UsageError("config precision 16 (float16 autocast) needs a CUDA device; use precision 32 or bf16 on " +
                     o.device.str());
  if (nn::cpu_bf16_precision(precision, o.device) && !nn::cpu_has_bf16_products())
    throw UsageError("config precision bf16 on the CPU needs oneDNN (libdnnl-dev) and a CPU with AVX512_BF16, which "
                     "this build or CPU lacks; use precision 32");
  const bool mbr = v.builds("mbr", o.loss_scales.at("mbr"));
  const bool simsr = v.builds("simsr", o.loss_scales.at("simsr"));
  if (mbr && !v.ema_branch) throw UsageError("agent " + v.name + ": latent reconstruction needs the EMA raw branch");
  if (mbr && o.projection_dim <= 0)
    throw UsageError("HRSSM: dyn_cont_stoch_size (projection dim) must be positive, got " +
                     std::to_string(o.projection_dim));
  if (simsr && v.pairs != SimilarityPairs::kSingle && !v.ema_branch)
    throw UsageError("agent " + v.name + ": this similarity loss needs the EMA raw branch");
}

// Fill the sizes one component takes from another, so callers set each size once.
WorldModelOptions derive_sizes(WorldModelOptions o) {
  o.rssm.embed_dim = o.encoder.embed_dim();
  o.decoder.feat_dim = o.rssm.feat_dim();
  o.decoder.image_size = o.encoder.image_size;
  o.decoder.channels = o.encoder.channels;
  o.decoder.minres = o.encoder.minres;
  o.heads.in = o.rssm.feat_dim();
  o.mask.image_size = o.encoder.image_size;
  validate(o);
  return o;
}

torch::nn::Linear make_projection(int64_t in, int64_t out) {
  torch::nn::Linear p(torch::nn::LinearOptions(in, out).bias(false));
  nn::trunc_normal_init_linear(p);
  return p;
}

// Rows where `first` holds take `init` (broadcast), the others keep `v`. first: bool (B, T).
torch::Tensor select_rows(const torch::Tensor& first, const torch::Tensor& init, const torch::Tensor& v) {
  std::vector<int64_t> shape(v.dim(), 1);
  shape[0] = first.size(0);
  shape[1] = first.size(1);
  return torch::where(first.view(shape), init.unsqueeze(0), v);
}

// (B, T, ...) shifted one step later along time: out[:, t] = v[:, t-1], out[:, 0] = 0.
torch::Tensor shift_in_time(const torch::Tensor& v) {
  const int64_t steps = v.size(1);
  return torch::cat({torch::zeros_like(v.narrow(1, 0, 1)), v.narrow(1, 0, steps - 1)}, 1);
}

int64_t all_parameters(const torch::nn::Module& m) {
  int64_t n = 0;
  for (const auto& p : m.parameters()) n += p.numel();
  return n;
}

}  // namespace

WorldModel::WorldModel(WorldModelOptions options)
    : options_(derive_sizes(std::move(options))),
      precision_(nn::parse_precision(options_.precision)),
      scaler_(precision_ == nn::Precision::kFloat16) {
  const WorldModelOptions& o = options_;
  // Registration order = initialisation order from torch's generator: the parts every variant
  // shares come first, so the same seed gives them the same weights whatever the variant.
  encoder = register_module("encoder", ConvEncoder(o.encoder));
  rssm = register_module("rssm", RSSM(o.rssm));
  if (has_term("image")) decoder = register_module("decoder", ConvDecoder(o.decoder));
  reward = register_module("reward", DiscHead(o.heads, /*outscale=*/0.0));
  cont = register_module("cont", BernoulliHead(o.heads, /*outscale=*/1.0));
  if (has_term("mbr")) projection = register_module("projection", make_projection(o.rssm.feat_dim(), o.projection_dim));
  if (o.variant.ema_branch) build_targets();
  to(o.device);
  if (o.variant.ema_branch) {
    encoder_ema_ = std::make_unique<EmaTarget>(*encoder, *target_encoder);
    rssm_ema_ = std::make_unique<EmaTarget>(*rssm, *target_rssm);
    if (projection) projection_ema_ = std::make_unique<EmaTarget>(*projection, *target_projection);
  }
  if (o.variant.masking) mask_ = std::make_unique<CubeMaskGenerator>(o.mask, Rng(o.seed).fork("mask"));
  optimizer_ = std::make_unique<torch::optim::Adam>(
      trainable_parameters(), torch::optim::AdamOptions(o.lr).eps(o.eps).weight_decay(o.weight_decay));
}

void WorldModel::build_targets() {
  // The reference deep-copies the online modules, which draws no random numbers: restore
  // torch's generator after building the copies (their initial values are overwritten by the
  // online weights anyway), so every later draw is the same with and without the EMA branch.
  const nn::GeneratorRestore restore(torch::kCPU);  // module initialisers draw from the CPU's
  target_encoder = register_module("target_encoder", ConvEncoder(options_.encoder));
  target_rssm = register_module("target_rssm", RSSM(options_.rssm));
  if (projection)
    target_projection =
        register_module("target_projection", make_projection(options_.rssm.feat_dim(), options_.projection_dim));
}

bool WorldModel::has_term(const std::string& name) const { return options_.variant.builds(name, scale(name)); }

double WorldModel::scale(const std::string& term) const {
  const auto it = options_.loss_scales.find(term);
  TORCH_CHECK(it != options_.loss_scales.end(), "loss term '", term, "' has no scale");
  return it->second;
}

bool WorldModel::reaches_representation(const std::string& head) const {
  const auto& heads = options_.grad_heads;
  return std::find(heads.begin(), heads.end(), head) != heads.end();
}

std::vector<torch::Tensor> WorldModel::trainable_parameters() {
  std::vector<torch::Tensor> out;
  for (const auto& p : parameters()) {
    if (p.requires_grad()) out.push_back(p);
  }
  return out;
}

std::map<std::string, int64_t> WorldModel::named_parameter_counts() const {
  std::map<std::string, int64_t> counts = {{"encoder", count_parameters(*encoder)},
                                           {"rssm", count_parameters(*rssm)},
                                           {"reward", count_parameters(*reward)},
                                           {"cont", count_parameters(*cont)}};
  if (decoder) counts["decoder"] = count_parameters(*decoder);
  if (projection) counts["projection"] = count_parameters(*projection);
  return counts;
}

std::map<std::string, int64_t> WorldModel::target_parameter_counts() const {
  std::map<std::string, int64_t> counts;
  if (target_encoder) counts["target_encoder"] = all_parameters(*target_encoder);
  if (target_rssm) counts["target_rssm"] = all_parameters(*target_rssm);
  if (target_projection) counts["target_projection"] = all_parameters(*target_projection);
  return counts;
}

torch::Tensor WorldModel::embed(const torch::Tensor& image_uint8) {
  return encoder(preprocess_image(image_uint8, device()));
}

torch::Tensor WorldModel::embed_feature_map(const torch::Tensor& image_uint8) {
  return encoder->feature_map(preprocess_image(image_uint8, device()));
}

torch::Tensor WorldModel::head_input(const torch::Tensor& f) const {
  // F.normalize's default eps, as the similarity loss normalises its features.
  return options_.variant.normalized_heads ? l2_normalize(f, 1e-12) : f;
}

torch::Tensor WorldModel::predict_reward(const torch::Tensor& f) { return reward->dist(head_input(f)).mode(); }

torch::Tensor WorldModel::predict_cont(const torch::Tensor& f) {
  return cont->dist(head_input(f)).mean().squeeze(-1);
}

RawBranch WorldModel::raw_branch(const State& post, const torch::Tensor& embed_raw, const torch::Tensor& action,
                                 const torch::Tensor& is_first, bool sample) {
  TORCH_CHECK(target_rssm, "raw_branch: this variant has no EMA branch");
  torch::NoGradGuard no_grad;
  const int64_t batch = embed_raw.size(0);
  const int64_t steps = embed_raw.size(1);
  const torch::Tensor h = post.deter.detach();
  RawBranch raw;
  // Posterior: from (h^m_t, e_t) at every step at once.
  raw.post = target_rssm->posterior_from(h.flatten(0, 1), embed_raw.flatten(0, 1), sample)
                 .unflatten_batch({batch, steps});
  // Prior: one img_step per step from (z^raw_{t-1}, h^m_{t-1}), or from the target's initial
  // state at step 0 and at episode starts, where the action is zero (as in observe).
  torch::Tensor first = is_first.to(torch::kBool).clone();
  first.select(1, 0).fill_(true);
  raw.action = scale_action(action) * (~first).unsqueeze(-1).to(action.scalar_type());
  const State init = target_rssm->initial(1);
  raw.prev.stoch = select_rows(first, init.stoch, shift_in_time(raw.post.stoch));
  raw.prev.deter = select_rows(first, init.deter, shift_in_time(h));
  raw.prev.logit = select_rows(first, init.logit, shift_in_time(raw.post.logit));
  raw.prior = target_rssm->img_step(raw.prev.flatten_batch(1), raw.action.flatten(0, 1), sample)
                  .unflatten_batch({batch, steps});
  return raw;
}

// Mask, embeddings, both branches' posteriors and priors, their features, the KL term.
void WorldModel::observe(Step& s) {
  const ModelInput& in = s.input;
  s.image_online = in.image;
  if (mask_) {
    if (!s.mask.defined()) s.mask = mask_->sample(in.image.size(0), in.image.size(1), device());
    s.image_online = apply_cube_mask(in.image, s.mask);
  }
  if (target_encoder) {
    torch::NoGradGuard no_grad;
    s.embed_raw = target_encoder(in.image);
  }
  s.embed_online = encoder(s.image_online);
  std::tie(s.post, s.prior) = rssm->observe(s.embed_online, in.action, in.is_first);
  s.kl = rssm->kl_loss(s.post, s.prior, options_.kl_free);
  add_terms(s, {{"dyn", s.kl.dyn}, {"rep", s.kl.rep}});
  s.feat_online = feat(s.post);
  s.prior_feat_online = feat(s.prior);
}

// image, reward, cont on the online posterior feature (detached for heads not in grad_heads).
void WorldModel::add_head_terms(Step& s) {
  const ModelInput& in = s.input;
  const torch::Tensor& f = s.feat_online;
  std::vector<LossTerm> group;
  if (decoder) {
    const torch::Tensor x = reaches_representation("decoder") ? f : f.detach();
    group.push_back({"image", image_nll(decoder(x), in.image).mean()});
  }
  // The reward and continue heads share one head input per gradient mode, so the normalised
  // ablation builds one normalisation of the feature, not one per head.
  torch::Tensor shared, detached;
  auto input_of = [&](const std::string& head) -> const torch::Tensor& {
    torch::Tensor& x = reaches_representation(head) ? shared : detached;
    if (!x.defined()) x = head_input(reaches_representation(head) ? f : f.detach());
    return x;
  };
  group.push_back({"reward", -reward->dist(input_of("reward")).log_prob(in.reward).mean()});
  group.push_back({"cont", -cont->dist(input_of("cont")).log_prob(in.cont.unsqueeze(-1)).mean()});
  add_terms(s, std::move(group));
}

// The raw branch and its features (no gradient).
void WorldModel::add_raw_branch(Step& s) {
  const ModelInput& in = s.input;
  s.raw = raw_branch(s.post, s.embed_raw, in.action, in.is_first);
  s.feat_raw = feat(s.raw->post);
  s.prior_feat_raw = feat(s.raw->prior);
}

void WorldModel::add_latent_reconstruction(Step& s) {
  s.proj_online = nn::linear(projection, s.feat_online);
  {
    torch::NoGradGuard no_grad;
    s.proj_raw = nn::linear(target_projection, s.feat_raw);
  }
  add_terms(s, {{"mbr", latent_reconstruction_loss(s.proj_online, s.proj_raw, options_.latent_eps)}});
}

torch::Tensor WorldModel::similarity_loss(Step& s) const {
  const ModelInput& in = s.input;
  switch (options_.variant.pairs) {
    case SimilarityPairs::kMaskedVsRaw:
      s.bisim = bisim_loss(s.feat_online, s.feat_raw, s.prior_feat_online, s.prior_feat_raw, in.reward,
                           in.is_first, options_.bisim);
      break;
    case SimilarityPairs::kMaskedBoth:
      s.bisim = bisim_loss(s.feat_online, s.feat_online, s.prior_feat_raw, s.prior_feat_raw, in.reward,
                           in.is_first, options_.bisim);
      break;
    case SimilarityPairs::kSingle:
      s.bisim = bisim_loss(s.feat_online, s.feat_online.detach(), s.prior_feat_online, s.prior_feat_online,
                           in.reward, in.is_first, options_.bisim);
      break;
  }
  return s.bisim->loss;
}

void WorldModel::add_terms(Step& s, std::vector<LossTerm> group) const {
  for (LossTerm& t : group) {
    const torch::Tensor scaled = scale(t.name) * t.value;
    s.model_loss = s.model_loss.defined() ? s.model_loss + scaled : scaled;
    s.terms.push_back(std::move(t));
  }
}

Step WorldModel::compute_loss(const ModelInput& input, torch::Tensor mask) {
  nn::Autocast autocast(precision());
  const nn::CpuBf16Products bf16(nn::cpu_bf16_precision(precision(), device()));  // optimize() holds one for the backward
  Step s;
  s.input = input;
  s.mask = std::move(mask);
  // model_loss grows left to right in term order, each group summed right after it is built:
  // the graph, and so the order in which backward accumulates gradients, is then fixed (the
  // dump-step parity references depend on it).
  observe(s);
  add_head_terms(s);
  if (target_rssm) add_raw_branch(s);
  if (projection) add_latent_reconstruction(s);
  if (has_term("simsr")) add_terms(s, {{"simsr", similarity_loss(s)}});
  // Imagination starts from the raw-branch posterior (z^raw_t, h^m_t) (docs/spec.md §11.2).
  s.start = s.raw ? State{s.raw->post.stoch, s.post.deter, s.raw->post.logit}.detach() : s.post.detach();
  fill_metrics(s);
  return s;
}

void WorldModel::fill_metrics(Step& s) const {
  Metrics& m = s.metrics;
  m["model_loss"] = s.model_loss.detach();
  for (const LossTerm& t : s.terms) m[t.name + "_loss"] = t.value.detach();
  m["kl"] = s.kl.value.detach().mean();
  torch::NoGradGuard no_grad;
  m["prior_ent"] = rssm->dist(s.prior.logit).entropy().mean();
  m["post_ent"] = rssm->dist(s.post.logit).entropy().mean();
  if (s.mask.defined()) m["mask_fraction"] = s.mask.mean();
}

void WorldModel::update_targets() {
  if (encoder_ema_) encoder_ema_->update(options_.encoder_tau);
  if (rssm_ema_) rssm_ema_->update(options_.dynamics_tau);
  // The projection is part of the reference's RSSM module, so it follows dynamics_tau.
  if (projection_ema_) projection_ema_->update(options_.dynamics_tau);
}

void WorldModel::set_gradient_sync(dist::Group* group, int64_t bucket_bytes) {
  grad_sync_ = group ? std::make_unique<dist::GradAverager>(*group, trainable_parameters(), bucket_bytes) : nullptr;
}

std::vector<std::string> WorldModel::optimize(Step& s) {
  const nn::CpuBf16Products bf16(nn::cpu_bf16_precision(precision(), device()));  // as compute_loss's forward
  dist::zero_grad(*optimizer_, grad_sync_.get());  // in place when data-parallel (dist/grad_sync.h)
  scaler_.scale(s.model_loss).backward();
  // Data-parallel: clipping and Adam see the gradient averaged over the ranks (as DDP), and the
  // finiteness check the mean loss, so a NaN on any rank skips the step on all of them alike.
  const dist::CheckedGradient checked = dist::check_gradient(s.model_loss, trainable_parameters(), options_.grad_clip,
                                                             scaler_, grad_sync_.get(), s.metrics, "model");
  if (checked.norm.defined()) s.metrics["model_grad_norm"] = checked.norm.detach();
  if (checked.verdict != nn::StepVerdict::kStep) dist::zero_grad(*optimizer_, grad_sync_.get());
  // A float16 overflow halved the loss scale: the step is skipped, and it is not a divergence.
  if (checked.verdict == nn::StepVerdict::kOverflow) return {};
  // One NaN or Inf update would poison the weights, Adam's moments and the EMA targets for good.
  if (checked.verdict == nn::StepVerdict::kNonFinite) {
    std::vector<std::string> bad;
    for (const LossTerm& t : s.terms)
      if (!nn::all_finite({t.value})) bad.push_back(t.name);
    if (bad.empty()) bad.push_back("gradient");
    return bad;
  }
  optimizer_->step();
  update_targets();
  return {};
}

TrainResult WorldModel::train_step(const Batch& batch) {
  Step s = compute_loss(preprocess(batch, device()));
  std::vector<std::string> nonfinite = optimize(s);
  return TrainResult{std::move(s.start), std::move(s.metrics), std::move(nonfinite)};
}

torch::Tensor Step::loss(const std::string& name) const {
  for (const LossTerm& t : terms)
    if (t.name == name) return t.value;
  return {};
}

std::map<std::string, torch::Tensor> Step::arrays() const {
  std::map<std::string, torch::Tensor> a = {
      {"mask", mask},
      {"wm/embed_online", embed_online},
      {"wm/embed_raw", embed_raw},
      {"wm/feat_online", feat_online},
      {"wm/prior_feat_online", prior_feat_online},
      {"wm/feat_raw", feat_raw},
      {"wm/prior_feat_raw", prior_feat_raw},
      {"wm/proj_online", proj_online},
      {"wm/proj_raw", proj_raw},
      {"wm/kl_value", kl.value}};
  auto add_state = [&a](const std::string& prefix, const State& st) {
    a[prefix + "/stoch"] = st.stoch;
    a[prefix + "/deter"] = st.deter;
    a[prefix + "/logit"] = st.logit;
  };
  add_state("wm/post", post);
  add_state("wm/prior", prior);
  if (raw) {
    add_state("wm/raw_post", raw->post);
    add_state("wm/raw_prev", raw->prev);
    add_state("wm/raw_prior", raw->prior);
    a["wm/raw_action"] = raw->action;
  }
  if (bisim) {
    a["wm/bisim_distance"] = bisim->distance;
    a["wm/bisim_next_distance"] = bisim->next_distance;
    a["wm/bisim_reward_distance"] = bisim->reward_distance;
    a["wm/bisim_target"] = bisim->target;
  }
  for (auto it = a.begin(); it != a.end();) it = it->second.defined() ? std::next(it) : a.erase(it);
  return a;
}

}  // namespace hrssm::world
