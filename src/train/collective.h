// What the driver needs from the other ranks of a data-parallel run (README "Scaling out"),
// behind one interface: with one process every call is a no-op that returns its argument, so
// the driver never asks whether it has a process group, and a single-process run makes no
// collective call at all (bit-identical to a run without the dist layer).
#pragma once

#include <torch/torch.h>

#include <cstdint>
#include <memory>
#include <vector>

#include "agent/agent.h"
#include "dist/group.h"
#include "train/logger.h"

namespace hrssm::train {

class Collective {
 public:
  virtual ~Collective() = default;
  virtual int size() const = 0;
  virtual int rank() const = 0;
  // Element-wise sums over the ranks of a few host numbers (same length on every rank).
  virtual std::vector<double> sum(std::vector<double> values) = 0;
  // The largest of the ranks' values.
  virtual int64_t max(int64_t value) = 0;
  // Whether any rank's flag is set (e.g. a stop request), the same answer on every rank.
  virtual bool any(bool flag) = 0;
  virtual void barrier() = 0;
  // Makes `agent` average its gradients over the ranks, in buckets of bucket_bytes.
  virtual void sync_gradients(agent::Agent& agent, int64_t bucket_bytes) = 0;
  // Every parameter and buffer of `agent` = rank 0's.
  virtual void broadcast_parameters(agent::Agent& agent) = 0;
  // Replaces the means `logger` holds since its last write by their average over the ranks;
  // std::logic_error when the ranks logged different names.
  virtual void average_logged(Logger& logger) = 0;
};

// One process: no ranks to talk to.
class SingleProcess final : public Collective {
 public:
  int size() const override { return 1; }
  int rank() const override { return 0; }
  std::vector<double> sum(std::vector<double> values) override { return values; }
  int64_t max(int64_t value) override { return value; }
  bool any(bool flag) override { return flag; }
  void barrier() override {}
  void sync_gradients(agent::Agent&, int64_t) override {}
  void broadcast_parameters(agent::Agent&) override {}
  void average_logged(Logger&) override {}
};

// The ranks of a dist::Group; the numbers travel as tensors on `device` (NCCL reduces device
// tensors only).
class GroupCollective final : public Collective {
 public:
  GroupCollective(dist::Group& group, torch::Device device) : group_(group), device_(device) {}
  int size() const override { return group_.size(); }
  int rank() const override { return group_.rank(); }
  std::vector<double> sum(std::vector<double> values) override;
  int64_t max(int64_t value) override;
  bool any(bool flag) override;
  void barrier() override { group_.barrier(); }
  void sync_gradients(agent::Agent& agent, int64_t bucket_bytes) override;
  void broadcast_parameters(agent::Agent& agent) override;
  void average_logged(Logger& logger) override;

 private:
  dist::Group& group_;
  torch::Device device_;
};

// GroupCollective over `group`, or SingleProcess when it is nullptr (world size 1).
std::unique_ptr<Collective> make_collective(dist::Group* group, torch::Device device);

}  // namespace hrssm::train
