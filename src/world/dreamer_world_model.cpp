#include "world/dreamer_world_model.h"

#include "nn/grad.h"
#include "world/param_count.h"

namespace hrssm::world {

DreamerWorldModelOptions DreamerWorldModelOptions::paper(int64_t action_dim) {
  DreamerWorldModelOptions o;
  o.rssm.action_dim = action_dim;
  return o;
}

DreamerWorldModelOptions DreamerWorldModelOptions::small(int64_t action_dim, int64_t image_size) {
  DreamerWorldModelOptions o;
  o.encoder.image_size = image_size;
  o.encoder.depth = 8;
  o.decoder.depth = 8;
  o.rssm.action_dim = action_dim;
  o.rssm.stoch = 8;
  o.rssm.discrete = 8;
  o.rssm.deter = 64;
  o.rssm.hidden = 64;
  o.heads.units = 64;
  o.heads.layers = 2;
  return o;
}

namespace {

// Fill the sizes one component takes from another, so callers set each size once.
DreamerWorldModelOptions derive_sizes(DreamerWorldModelOptions o) {
  o.rssm.embed_dim = o.encoder.embed_dim();
  o.decoder.feat_dim = o.rssm.feat_dim();
  o.decoder.image_size = o.encoder.image_size;
  o.decoder.channels = o.encoder.channels;
  o.decoder.minres = o.encoder.minres;
  o.heads.in = o.rssm.feat_dim();
  return o;
}

}  // namespace

DreamerWorldModel::DreamerWorldModel(DreamerWorldModelOptions options)
    : options_(derive_sizes(std::move(options))) {
  encoder = register_module("encoder", ConvEncoder(options_.encoder));
  rssm = register_module("rssm", RSSM(options_.rssm));
  decoder = register_module("decoder", ConvDecoder(options_.decoder));
  reward = register_module("reward", DiscHead(options_.heads, /*outscale=*/0.0));
  cont = register_module("cont", BernoulliHead(options_.heads, /*outscale=*/1.0));
  to(options_.device);
  optimizer_ = std::make_unique<torch::optim::Adam>(
      trainable_parameters(), torch::optim::AdamOptions(options_.lr).eps(options_.eps));
}

std::vector<torch::Tensor> DreamerWorldModel::trainable_parameters() {
  std::vector<torch::Tensor> out;
  for (const auto& p : parameters()) {
    if (p.requires_grad()) out.push_back(p);
  }
  return out;
}

std::map<std::string, int64_t> DreamerWorldModel::named_parameter_counts() const {
  return {{"encoder", count_parameters(*encoder)},
          {"rssm", count_parameters(*rssm)},
          {"decoder", count_parameters(*decoder)},
          {"reward", count_parameters(*reward)},
          {"cont", count_parameters(*cont)}};
}

torch::Tensor DreamerWorldModel::embed(const torch::Tensor& image_uint8) {
  return encoder(preprocess_image(image_uint8, options_.device));
}

DreamerWorldModel::LossTerms DreamerWorldModel::compute_loss(const ModelInput& input) {
  const torch::Tensor embedding = encoder(input.image);
  auto [post, prior] = rssm->observe(embedding, input.action, input.is_first);
  const KLLoss kl = rssm->kl_loss(post, prior, options_.kl_free, options_.dyn_scale, options_.rep_scale);
  // grad_heads = [decoder, reward, cont]: every head sees the non-detached posterior feature.
  const torch::Tensor f = feat(post);
  const torch::Tensor image_loss = image_nll(decoder(f), input.image).mean();
  const torch::Tensor reward_loss = -reward->dist(f).log_prob(input.reward).mean();
  const torch::Tensor cont_loss = -cont->dist(f).log_prob(input.cont.unsqueeze(-1)).mean();

  LossTerms out;
  out.model_loss = kl.loss + options_.image_scale * image_loss +
                   options_.reward_scale * reward_loss + options_.cont_scale * cont_loss;
  Metrics& m = out.metrics;
  m["model_loss"] = out.model_loss.detach();
  m["image_loss"] = image_loss.detach();
  m["reward_loss"] = reward_loss.detach();
  m["cont_loss"] = cont_loss.detach();
  m["kl"] = kl.value.mean().detach();
  m["dyn_loss"] = kl.dyn.detach();
  m["rep_loss"] = kl.rep.detach();
  {
    torch::NoGradGuard no_grad;
    m["prior_ent"] = rssm->dist(prior.logit).entropy().mean();
    m["post_ent"] = rssm->dist(post.logit).entropy().mean();
  }
  out.post = std::move(post);
  out.prior = std::move(prior);
  return out;
}

TrainResult DreamerWorldModel::train_step(const Batch& batch) {
  const ModelInput input = preprocess(batch, options_.device);
  LossTerms terms = compute_loss(input);
  optimizer_->zero_grad();
  terms.model_loss.backward();
  const std::vector<torch::Tensor> params = trainable_parameters();
  const torch::Tensor grad_norm = nn::clip_grad_norm(params, options_.grad_clip);
  optimizer_->step();
  TrainResult result;
  result.start = terms.post.detach();
  result.metrics = std::move(terms.metrics);
  if (grad_norm.defined()) result.metrics["model_grad_norm"] = grad_norm.detach();
  return result;
}

}  // namespace hrssm::world
