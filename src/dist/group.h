// Data-parallel communication on torch's c10d (README "Scaling out"): rendezvous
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
  std::string backend = "auto";  // auto (nccl when each rank has a GPU of its own, see choose_backend) | gloo | nccl
  torch::Device device = torch::kCPU;  // where the tensors of the collectives live
  // How long the rendezvous waits for the master and for all ranks to join.
  std::chrono::milliseconds connect_timeout{60000};
  // How long one collective waits for the other ranks (rank 0 evaluates alone meanwhile).
  std::chrono::milliseconds timeout{1800000};
};

// Where a group is made: what backend "auto" may pick, and whether "nccl" can work.
struct BackendPlace {
  bool nccl_built = false;    // this build has c10d's NCCL backend
  bool cuda_device = false;   // the collectives' tensors live on a GPU
  int ranks_per_machine = 1;  // ranks that share this machine's GPUs
  int cuda_devices = 0;       // GPUs this machine has
  std::string device = "cpu"; // for messages
};
// "gloo" or "nccl" for `backend` at `place`: auto = nccl for CUDA tensors when the build has it
// and every rank of the machine has a GPU of its own (NCCL refuses two ranks on one GPU), else
// gloo. DistError when nccl is asked for where it cannot work, or the name is unknown.
std::string choose_backend(const std::string& backend, const BackendPlace& place);
// choose_backend for this process: its build, `device`, this machine's GPU count and
// ranks_on_this_machine(world_size).
std::string resolve_backend(const std::string& backend, const torch::Device& device, int world_size = 1);
// torchrun's LOCAL_WORLD_SIZE when set, else world_size (hrssm train --nproc runs every rank on
// one machine).
int ranks_on_this_machine(int world_size);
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
