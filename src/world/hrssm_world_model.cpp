#include "world/hrssm_world_model.h"

#include <ATen/CPUGeneratorImpl.h>

#include <mutex>

#include "common/error.h"
#include "nn/grad.h"
#include "nn/init.h"
#include "world/hrssm_losses.h"
#include "world/param_count.h"

namespace hrssm::world {

HrssmWorldModelOptions HrssmWorldModelOptions::paper(int64_t action_dim, const std::string& agent) {
  HrssmWorldModelOptions o;
  o.base = DreamerWorldModelOptions::paper(action_dim);
  o.variant = HrssmVariant::from_agent(agent);
  return o;
}

HrssmWorldModelOptions HrssmWorldModelOptions::small(int64_t action_dim, int64_t image_size,
                                                     const std::string& agent) {
  HrssmWorldModelOptions o;
  o.base = DreamerWorldModelOptions::small(action_dim, image_size);
  o.variant = HrssmVariant::from_agent(agent);
  o.projection_dim = 8;
  return o;
}

namespace {

// Sizes one component takes from another (as the baseline does), so callers set each once.
HrssmWorldModelOptions derive_sizes(HrssmWorldModelOptions o) {
  o.base.rssm.embed_dim = o.base.encoder.embed_dim();
  o.base.heads.in = o.base.rssm.feat_dim();
  o.mask.image_size = o.base.encoder.image_size;
  o.variant.validate();
  if (o.variant.latent_reconstruction && o.projection_dim <= 0)
    throw UsageError("HRSSM: dyn_cont_stoch_size (projection dim) must be positive, got " +
                     std::to_string(o.projection_dim));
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

}  // namespace

HrssmWorldModel::HrssmWorldModel(HrssmWorldModelOptions options) : options_(derive_sizes(std::move(options))) {
  const DreamerWorldModelOptions& b = options_.base;
  encoder = register_module("encoder", ConvEncoder(b.encoder));
  rssm = register_module("rssm", RSSM(b.rssm));
  reward = register_module("reward", DiscHead(b.heads, /*outscale=*/0.0));
  cont = register_module("cont", BernoulliHead(b.heads, /*outscale=*/1.0));
  // Built last, so that the modules every variant shares get the same initial weights from
  // the same seed whether or not the variant has a projection.
  if (options_.variant.latent_reconstruction)
    projection = register_module("projection", make_projection(b.rssm.feat_dim(), options_.projection_dim));
  if (options_.variant.ema_branch) build_targets();
  to(b.device);
  if (options_.variant.ema_branch) {
    encoder_ema_ = std::make_unique<EmaTarget>(*encoder, *target_encoder);
    rssm_ema_ = std::make_unique<EmaTarget>(*rssm, *target_rssm);
    if (projection) projection_ema_ = std::make_unique<EmaTarget>(*projection, *target_projection);
  }
  if (options_.variant.masking)
    mask_ = std::make_unique<CubeMaskGenerator>(options_.mask, Rng(options_.seed).fork("mask"));
  optimizer_ = std::make_unique<torch::optim::Adam>(trainable_parameters(),
                                                    torch::optim::AdamOptions(b.lr).eps(b.eps));
}

void HrssmWorldModel::build_targets() {
  // The reference deep-copies the online modules, which draws no random numbers: restore
  // torch's generator after building the copies (their initial values are overwritten by the
  // online weights anyway), so every later draw is the same with and without the EMA branch.
  at::Generator gen = at::detail::getDefaultCPUGenerator();  // shares the default generator
  torch::Tensor saved;
  {
    std::lock_guard<std::mutex> lock(gen.mutex());
    saved = gen.get_state();
  }
  const DreamerWorldModelOptions& b = options_.base;
  target_encoder = register_module("target_encoder", ConvEncoder(b.encoder));
  target_rssm = register_module("target_rssm", RSSM(b.rssm));
  if (projection)
    target_projection =
        register_module("target_projection", make_projection(b.rssm.feat_dim(), options_.projection_dim));
  std::lock_guard<std::mutex> lock(gen.mutex());
  gen.set_state(saved);
}

std::vector<torch::Tensor> HrssmWorldModel::trainable_parameters() {
  std::vector<torch::Tensor> out;
  for (const auto& p : parameters()) {
    if (p.requires_grad()) out.push_back(p);
  }
  return out;
}

std::map<std::string, int64_t> HrssmWorldModel::named_parameter_counts() const {
  std::map<std::string, int64_t> counts = {{"encoder", count_parameters(*encoder)},
                                           {"rssm", count_parameters(*rssm)},
                                           {"reward", count_parameters(*reward)},
                                           {"cont", count_parameters(*cont)}};
  if (projection) counts["projection"] = count_parameters(*projection);
  return counts;
}

std::map<std::string, int64_t> HrssmWorldModel::target_parameter_counts() const {
  auto all = [](const torch::nn::Module& m) {
    int64_t n = 0;
    for (const auto& p : m.parameters()) n += p.numel();
    return n;
  };
  std::map<std::string, int64_t> counts;
  if (target_encoder) counts["target_encoder"] = all(*target_encoder);
  if (target_rssm) counts["target_rssm"] = all(*target_rssm);
  if (target_projection) counts["target_projection"] = all(*target_projection);
  return counts;
}

torch::Tensor HrssmWorldModel::embed(const torch::Tensor& image_uint8) {
  return encoder(preprocess_image(image_uint8, device()));
}

torch::Tensor HrssmWorldModel::head_input(const torch::Tensor& f) {
  // F.normalize's default eps, as the similarity loss normalises its features.
  return options_.variant.normalized_heads ? l2_normalize(f, 1e-12) : f;
}

RawBranch HrssmWorldModel::raw_branch(const State& post, const torch::Tensor& embed_raw,
                                      const torch::Tensor& action, const torch::Tensor& is_first,
                                      bool sample) {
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

torch::Tensor HrssmWorldModel::similarity_loss(Step& s) {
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

HrssmWorldModel::Step HrssmWorldModel::compute_loss(const ModelInput& input, torch::Tensor mask) {
  const HrssmVariant& v = options_.variant;
  const DreamerWorldModelOptions& b = options_.base;
  Step s;
  s.input = input;
  s.image_online = input.image;
  if (v.masking) {
    s.mask = mask.defined() ? mask : mask_->sample(input.image.size(0), input.image.size(1), device());
    s.image_online = apply_cube_mask(input.image, s.mask);
  }
  if (v.ema_branch) {
    torch::NoGradGuard no_grad;
    s.embed_raw = target_encoder(input.image);
  }
  s.embed_online = encoder(s.image_online);
  std::tie(s.post, s.prior) = rssm->observe(s.embed_online, input.action, input.is_first);
  s.kl = rssm->kl_loss(s.post, s.prior, b.kl_free, b.dyn_scale, b.rep_scale);
  s.feat_online = feat(s.post);
  s.prior_feat_online = feat(s.prior);
  // grad_heads = [reward, cont]: both read the mask branch's non-detached posterior feature.
  const torch::Tensor head_in = head_input(s.feat_online);
  s.reward_loss = -reward->dist(head_in).log_prob(input.reward).mean();
  s.cont_loss = -cont->dist(head_in).log_prob(input.cont.unsqueeze(-1)).mean();
  s.model_loss = s.kl.loss + b.reward_scale * s.reward_loss + b.cont_scale * s.cont_loss;

  if (v.ema_branch) {
    s.raw = raw_branch(s.post, s.embed_raw, input.action, input.is_first);
    s.feat_raw = feat(s.raw->post);
    s.prior_feat_raw = feat(s.raw->prior);
  }
  if (v.latent_reconstruction) {
    s.proj_online = projection(s.feat_online);
    {
      torch::NoGradGuard no_grad;
      s.proj_raw = target_projection(s.feat_raw);
    }
    s.mbr_loss = latent_reconstruction_loss(s.proj_online, s.proj_raw, options_.latent_eps);
    s.model_loss = s.model_loss + options_.mbr_scale * s.mbr_loss;
  }
  if (v.similarity) {
    s.simsr_loss = similarity_loss(s);
    s.model_loss = s.model_loss + options_.simsr_scale * s.simsr_loss;
  }
  // Imagination starts from the raw-branch posterior (z^raw_t, h^m_t) (docs/spec.md §11.2).
  s.start = v.ema_branch ? State{s.raw->post.stoch, s.post.deter, s.raw->post.logit}.detach() : s.post.detach();
  fill_metrics(s);
  return s;
}

void HrssmWorldModel::fill_metrics(Step& s) const {
  Metrics& m = s.metrics;
  m["model_loss"] = s.model_loss.detach();
  m["reward_loss"] = s.reward_loss.detach();
  m["cont_loss"] = s.cont_loss.detach();
  m["kl"] = s.kl.value.detach().mean();
  m["dyn_loss"] = s.kl.dyn.detach();
  m["rep_loss"] = s.kl.rep.detach();
  if (s.mbr_loss.defined()) m["mbr_loss"] = s.mbr_loss.detach();
  if (s.simsr_loss.defined()) m["simsr_loss"] = s.simsr_loss.detach();
  torch::NoGradGuard no_grad;
  m["prior_ent"] = rssm->dist(s.prior.logit).entropy().mean();
  m["post_ent"] = rssm->dist(s.post.logit).entropy().mean();
  if (s.mask.defined()) m["mask_fraction"] = s.mask.mean();
}

void HrssmWorldModel::update_targets() {
  if (encoder_ema_) encoder_ema_->update(options_.encoder_tau);
  if (rssm_ema_) rssm_ema_->update(options_.dynamics_tau);
  // The projection is part of the reference's RSSM module, so it follows dynamics_tau.
  if (projection_ema_) projection_ema_->update(options_.dynamics_tau);
}

void HrssmWorldModel::optimize(Step& s) {
  optimizer_->zero_grad();
  s.model_loss.backward();
  const torch::Tensor grad_norm = nn::clip_grad_norm(trainable_parameters(), options_.base.grad_clip);
  optimizer_->step();
  update_targets();
  if (grad_norm.defined()) s.metrics["model_grad_norm"] = grad_norm.detach();
}

TrainResult HrssmWorldModel::train_step(const Batch& batch) {
  Step s = compute_loss(preprocess(batch, device()));
  optimize(s);
  return TrainResult{std::move(s.start), std::move(s.metrics)};
}

std::unique_ptr<WorldModel> make_hrssm_world_model(const std::string& agent, HrssmWorldModelOptions options) {
  const HrssmVariant requested = options.variant;
  options.variant = HrssmVariant::from_agent(agent);
  // The reference's --nomlr / --nosimsr switches, when set on the options, still apply.
  options.variant.latent_reconstruction = options.variant.latent_reconstruction && requested.latent_reconstruction;
  options.variant.similarity = options.variant.similarity && requested.similarity;
  return std::make_unique<HrssmWorldModel>(std::move(options));
}

}  // namespace hrssm::world
