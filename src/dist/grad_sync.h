// Gradient averaging over ranks in flat buckets, as torch's DistributedDataParallel does
// (bucketed all-reduce of .grad, then divide by the world size), called between backward and
// the optimiser step so that clipping and Adam see the averaged gradient on every rank.
#pragma once

#include <torch/torch.h>

#include <cstdint>
#include <vector>

#include "dist/group.h"

namespace hrssm::dist {

class GradAverager {
 public:
  // `params`: the tensors whose .grad to average, in a fixed order (the same on every rank).
  // Buckets of at most bucket_bytes each (a parameter larger than that gets its own); the last
  // bucket has one extra element that carries a scalar through the same call (see average()).
  GradAverager(Group& group, std::vector<torch::Tensor> params, int64_t bucket_bytes);

  // Averages every .grad over the ranks (one all-reduce per bucket) and returns the mean over
  // ranks of `scalar` (0-dim; e.g. the loss, so that a NaN or Inf on any rank is seen by all).
  // A parameter without a gradient contributes zeros and gets the averaged gradient.
  // After the first call each .grad is a view into its bucket, so later backward passes
  // accumulate there directly and nothing is packed, as long as the gradients are zeroed in
  // place (zero_grad below) and not set to None.
  torch::Tensor average(const torch::Tensor& scalar);

  // Zeroes every .grad in place: one fill per bucket for the gradients that alias it. What
  // LibTorch 1.13's Optimizer::zero_grad() does, where 2.x's default (set_to_none) would drop the
  // aliases, so that backward allocated a new .grad and average() copied it in, every step.
  void zero_grad();

  size_t buckets() const { return buckets_.size(); }

 private:
  struct Slot {
    size_t param;    // index into params_
    int64_t offset;  // into the bucket
    int64_t numel;
  };
  struct Bucket {
    torch::Tensor flat;  // reused between steps
    std::vector<Slot> slots;
  };
  Group& group_;
  std::vector<torch::Tensor> params_;
  std::vector<Bucket> buckets_;
  double inverse_size_;
};

// The gradients' reset before a backward pass: in place through `sync` when data-parallel (its
// buckets stay the gradients' memory), else the optimiser's own zero_grad().
void zero_grad(torch::optim::Optimizer& optimizer, GradAverager* sync);

}  // namespace hrssm::dist
