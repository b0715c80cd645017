// Data-parallel communication on torch's c10d (issue 17; README "Scaling out"): rendezvous
// through a TCPStore that rank 0 hosts, then one process group (Gloo for CPU tensors, NCCL for
// CUDA tensors in CUDA builds) for the collectives the training step needs.
//
// Every c10d call of the program is in group.cpp, behind this header (which names no c10d
// type), so the layers above never see the API differences between LibTorch 1.13 and 2.x.
// With world size 1 there is no Group at all: callers hold a null pointer and skip every
// collective, which keeps single-process runs bit-identical to the code before this layer.
#pragma once

#include <torch/torch.h>

#include <chrono>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace hrssm::dist {

// A collective or the rendezvous failed: another rank died, the network broke, a timeout
// passed. The message says which rank saw it and what it was doing.
class DistError : public std::runtime_error {
 public:
  explicit DistError(const std::string& what) : std::runtime_error(what) {}
};

struct GroupOptions {
  int rank = 0;
  int world_size = 1;
  std::string master_addr = "127.0.0.1";  // where rank 0 hosts the store (and every rank dials)
  int master_port = 29500;
  std::string backend = "auto";  // auto (nccl for CUDA tensors when built with it) | gloo | nccl
  torch::Device device = torch::kCPU;  // where the tensors of the collectives live
  // How long the rendezvous waits for the master and for all ranks to join.
  std::chrono::milliseconds connect_timeout{60000};
  // How long one collective waits for the other ranks (rank 0 evaluates alone meanwhile).
  std::chrono::milliseconds timeout{1800000};
};

// "gloo" or "nccl" for `backend` on `device`; DistError when NCCL is asked for but this build
// has none (or the device is not CUDA), or the name is unknown.
std::string resolve_backend(const std::string& backend, const torch::Device& device);
// Whether this build can make an NCCL group.
bool have_nccl();

class Group {
 public:
  // Rendezvous and group creation. DistError (never a hang) when the port is taken (rank 0),
  // the master cannot be reached, the ranks disagree on the world size, a rank joins twice, or
  // not every rank arrives within connect_timeout.
  static std::unique_ptr<Group> connect(const GroupOptions& options);
  ~Group();

  int rank() const { return options_.rank; }
  int size() const { return options_.world_size; }
  const std::string& backend() const { return backend_; }
  const GroupOptions& options() const { return options_; }

  // In place: tensors = rank 0's values, packed into one flat buffer per dtype (one call each).
  void broadcast(const std::vector<torch::Tensor>& tensors);
  // In place: t = the sum over ranks. t must be contiguous (a flat bucket).
  void all_reduce_sum(torch::Tensor& t);
  // Every rank's `t` (same shape on all), concatenated along dim 0 in rank order.
  torch::Tensor all_gather(const torch::Tensor& t);
  void barrier();

 private:
  struct Impl;
  Group(GroupOptions options, std::string backend, std::unique_ptr<Impl> impl);
  GroupOptions options_;
  std::string backend_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace hrssm::dist
