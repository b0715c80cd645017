// The one file that calls c10d (see group.h). Written against the API common to LibTorch 1.13
// (Debian's, CPU) and 2.x (CUDA builds). The 2.x differences handled here:
//  - ProcessGroupGloo / ProcessGroupNCCL derive from c10d::ProcessGroup in 1.13 and from
//    c10d::Backend in 2.x: we hold the concrete classes and call only their own virtuals
//    (broadcast, allreduce, allgather, barrier), which both versions declare alike.
//  - TCPStoreOptions gained fields in 2.x (useLibUV, masterListenFd); only the ones 1.13 has
//    are set (port, isServer, numWorkers, waitWorkers, timeout, multiTenant).
//  - ReduceOp became a class in 2.x; the default of AllreduceOptions (SUM) is used, never named.
//  - ProcessGroupGloo::Options::create(timeout), its `devices` and `threads` and
//    createDeviceForHostname are unchanged between the two.
//  - NCCL exists only where the build defines USE_C10D_NCCL, and Gloo where it defines
//    USE_C10D_GLOO: TORCH_CXX_FLAGS of the LibTorch we build against set them (Debian's 1.13
//    sets USE_C10D_GLOO only), so this file follows what that LibTorch was built with.
//    -DHRSSM_NCCL=OFF (HRSSM_NO_NCCL) leaves the NCCL branch out of a CUDA build: Gloo then
//    carries CUDA tensors too (through host copies).
#include "dist/group.h"

#if defined(USE_C10D_NCCL) && !defined(HRSSM_NO_NCCL)
#define HRSSM_WITH_NCCL 1
#endif

#ifndef USE_C10D_GLOO
#error "this LibTorch was built without Gloo (TORCH_CXX_FLAGS lack USE_C10D_GLOO)"
#endif
#include <torch/csrc/distributed/c10d/PrefixStore.hpp>
#include <torch/csrc/distributed/c10d/ProcessGroupGloo.hpp>
#include <torch/csrc/distributed/c10d/TCPStore.hpp>
#ifdef HRSSM_WITH_NCCL
#include <torch/csrc/distributed/c10d/ProcessGroupNCCL.hpp>
#endif

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <thread>

namespace hrssm::dist {
namespace {

std::string where(const GroupOptions& o) { return o.master_addr + ":" + std::to_string(o.master_port); }

std::string seconds(std::chrono::milliseconds ms) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g s", static_cast<double>(ms.count()) / 1000.0);
  return buf;
}

std::string first_line(const std::string& s) { return s.substr(0, s.find('\n')); }

std::string what_of(const std::exception& e) {
  if (const auto* c = dynamic_cast<const c10::Error*>(&e)) return first_line(c->what_without_backtrace());
  return first_line(e.what());
}

std::vector<uint8_t> bytes_of(const std::string& s) { return {s.begin(), s.end()}; }
std::string string_of(const std::vector<uint8_t>& b) { return {b.begin(), b.end()}; }

}  // namespace

bool have_nccl() {
#ifdef HRSSM_WITH_NCCL
  return true;
#else
  return false;
#endif
}

std::string choose_backend(const std::string& backend, const BackendPlace& place) {
  if (backend == "gloo") return "gloo";
  const bool nccl_fits = place.cuda_device && place.ranks_per_machine <= place.cuda_devices;
  if (backend == "nccl") {
    if (!place.nccl_built) throw DistError("backend nccl: this build of hrssm has no NCCL (a CPU LibTorch); use gloo");
    if (!place.cuda_device) throw DistError("backend nccl needs a CUDA device, got " + place.device + "; use gloo");
    if (!nccl_fits)
      throw DistError("backend nccl needs one GPU per rank: " + std::to_string(place.ranks_per_machine) +
                      " ranks on this machine, " + std::to_string(place.cuda_devices) + " GPU(s); use gloo");
    return "nccl";
  }
  // NCCL refuses two ranks on one GPU; Gloo shares it (and carries CUDA tensors through the host).
  if (backend == "auto") return place.nccl_built && nccl_fits ? "nccl" : "gloo";
  throw DistError("unknown backend '" + backend + "' (gloo, nccl or auto)");
}

int ranks_on_this_machine(int world_size) {
  // torchrun's LOCAL_WORLD_SIZE; without it every rank is local (hrssm train --nproc).
  const char* local = std::getenv("LOCAL_WORLD_SIZE");
  if (local && *local) {
    char* end = nullptr;
    const long n = std::strtol(local, &end, 10);
    if (*end == '\0' && n >= 1) return static_cast<int>(n);
  }
  return std::max(world_size, 1);
}

std::string resolve_backend(const std::string& backend, const torch::Device& device, int world_size) {
  BackendPlace place;
  place.nccl_built = have_nccl();
  place.cuda_device = device.is_cuda();
  place.ranks_per_machine = ranks_on_this_machine(world_size);
  place.cuda_devices = device.is_cuda() ? static_cast<int>(torch::cuda::device_count()) : 0;
  place.device = device.str();
  return choose_backend(backend, place);
}

struct Group::Impl {
  c10::intrusive_ptr<c10d::Store> store;
  c10::intrusive_ptr<c10d::ProcessGroupGloo> gloo;
#ifdef HRSSM_WITH_NCCL
  c10::intrusive_ptr<c10d::ProcessGroupNCCL> nccl;
#endif
  std::chrono::milliseconds timeout;
  int rank = 0;
  // all_gather's output tensors, reused while the shape and dtype stay the same.
  std::vector<std::vector<at::Tensor>> gather_out;

  // One collective on whichever group exists, waited for with the timeout. A peer that died
  // closes its sockets, so Gloo fails at once instead of waiting out the timeout.
  template <class F>
  void run(const char* what, F&& op) {
    c10::intrusive_ptr<c10d::Work> work;
    try {
#ifdef HRSSM_WITH_NCCL
      if (nccl) work = op(*nccl);
#endif
      if (gloo) work = op(*gloo);
      work->wait(timeout);
    } catch (const std::exception& e) {
      throw DistError("rank " + std::to_string(rank) + ": " + what +
                      " failed (another rank stopped, or the network between ranks broke): " + what_of(e));
    }
  }
};

Group::Group(GroupOptions options, std::string backend, std::unique_ptr<Impl> impl)
    : options_(std::move(options)), backend_(std::move(backend)), impl_(std::move(impl)) {}

Group::~Group() = default;

std::unique_ptr<Group> Group::connect(const GroupOptions& o) {
  if (o.world_size < 1) throw DistError("world size must be >= 1, got " + std::to_string(o.world_size));
  if (o.rank < 0 || o.rank >= o.world_size)
    throw DistError("rank " + std::to_string(o.rank) + " is outside world size " + std::to_string(o.world_size));
  if (o.master_port < 1 || o.master_port > 65535)
    throw DistError("master port must be in 1..65535, got " + std::to_string(o.master_port));
  const std::string backend = resolve_backend(o.backend, o.device, o.world_size);
  auto impl = std::make_unique<Impl>();
  impl->timeout = o.timeout;
  impl->rank = o.rank;

  c10d::TCPStoreOptions so;
  so.port = static_cast<std::uint16_t>(o.master_port);
  so.isServer = o.rank == 0;
  so.waitWorkers = false;  // the join check below waits, with a message that says who is missing
  so.timeout = o.connect_timeout;
  c10::intrusive_ptr<c10d::Store> tcp;
  try {
    tcp = c10::make_intrusive<c10d::TCPStore>(o.master_addr, so);
  } catch (const std::exception& e) {
    if (o.rank == 0)
      throw DistError("rank 0 cannot host the rendezvous store on " + where(o) + " (port in use?): " + what_of(e) +
                      "; choose another port (--master HOST:PORT or MASTER_PORT)");
    throw DistError("rank " + std::to_string(o.rank) + " cannot reach the rendezvous store of rank 0 at " + where(o) +
                    " within " + seconds(o.connect_timeout) + " (is rank 0 running, and is the address right?): " +
                    what_of(e));
  }
  // Keys of this program's rendezvous, apart from anything else that might share the store.
  impl->store = c10::make_intrusive<c10d::PrefixStore>("hrssm", tcp);
  c10d::Store& store = *impl->store;
  store.setTimeout(o.connect_timeout);
  const std::string me = std::to_string(o.rank);
  try {
    if (store.add("joined/" + me, 1) != 1)
      throw DistError("rank " + me + " joined the rendezvous at " + where(o) + " twice: two processes have RANK=" + me);
    store.set("world_size/" + me, bytes_of(std::to_string(o.world_size)));
    // Rank 0's world size is the run's: every rank compares its own with it, and a rank that
    // disagrees leaves the reason in the store, where the waiting ranks read it.
    const std::string theirs = string_of(store.get("world_size/0"));
    if (theirs != std::to_string(o.world_size)) {
      const std::string why = "world size mismatch: rank " + me + " was started with world size " +
                              std::to_string(o.world_size) + ", rank 0 with " + theirs;
      store.set("mismatch", bytes_of(why));
      throw DistError(why);
    }
    store.add("joined", 1);
    // Everyone waits until all ranks have joined (or the timeout names how many did).
    const auto deadline = std::chrono::steady_clock::now() + o.connect_timeout;
    while (store.add("joined", 0) < o.world_size) {
      if (store.check({"mismatch"})) throw DistError("rank " + me + ": " + string_of(store.get("mismatch")));
      if (std::chrono::steady_clock::now() > deadline)
        throw DistError("only " + std::to_string(store.add("joined", 0)) + " of " + std::to_string(o.world_size) +
                        " ranks joined the rendezvous at " + where(o) + " within " + seconds(o.connect_timeout));
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
  } catch (const DistError&) {
    throw;
  } catch (const std::exception& e) {
    throw DistError("rank " + me + ": rendezvous at " + where(o) + " failed within " + seconds(o.connect_timeout) +
                    " (a rank is missing or rank 0 stopped): " + what_of(e));
  }

  try {
#ifdef HRSSM_WITH_NCCL
    if (backend == "nccl") {
      auto opts = c10d::ProcessGroupNCCL::Options::create();
      opts->timeout = o.timeout;
      impl->nccl = c10::make_intrusive<c10d::ProcessGroupNCCL>(impl->store, o.rank, o.world_size, opts);
    }
#endif
    if (backend == "gloo") {
      auto opts = c10d::ProcessGroupGloo::Options::create(o.connect_timeout);
      // The address this rank is reached at: the master's interface on one machine (loopback in
      // tests); on a cluster, the host's own name (createDefaultDevice resolves it).
      // GLOO_SOCKET_IFNAME names the interface, as in torch.distributed.
      const bool local = o.master_addr == "127.0.0.1" || o.master_addr == "localhost";
      const char* ifname = std::getenv("GLOO_SOCKET_IFNAME");
      opts->devices.push_back(ifname && *ifname ? c10d::ProcessGroupGloo::createDeviceForInterface(ifname)
                              : local          ? c10d::ProcessGroupGloo::createDeviceForHostname("127.0.0.1")
                                               : c10d::ProcessGroupGloo::createDefaultDevice());
      opts->threads = 1;  // one stream of collectives per step
      impl->gloo = c10::make_intrusive<c10d::ProcessGroupGloo>(impl->store, o.rank, o.world_size, opts);
      // Collectives after the connection phase wait up to the (longer) op timeout.
      impl->gloo->getOptions()->timeout = o.timeout;
    }
  } catch (const std::exception& e) {
    throw DistError("rank " + me + ": cannot connect the " + backend + " process group of " +
                    std::to_string(o.world_size) + " ranks within " + seconds(o.connect_timeout) + ": " + what_of(e));
  }
  return std::unique_ptr<Group>(new Group(o, backend, std::move(impl)));
}

void Group::broadcast(const std::vector<torch::Tensor>& tensors) {
  torch::NoGradGuard no_grad;
  // One flat buffer per dtype (and device), broadcast in one call each, then unpacked.
  std::map<std::pair<int, std::string>, std::vector<torch::Tensor>> groups;
  for (const auto& t : tensors)
    if (t.defined() && t.numel() > 0)
      groups[{static_cast<int>(t.scalar_type()), t.device().str()}].push_back(t);
  for (auto& [key, ts] : groups) {
    std::vector<torch::Tensor> flats;
    for (const auto& t : ts) flats.push_back(t.detach().reshape({-1}));
    std::vector<at::Tensor> buf{torch::cat(flats)};
    impl_->run("broadcast", [&](auto& pg) { return pg.broadcast(buf, c10d::BroadcastOptions()); });
    int64_t offset = 0;
    for (auto& t : ts) {
      t.detach().copy_(buf[0].narrow(0, offset, t.numel()).view_as(t));
      offset += t.numel();
    }
  }
}

void Group::all_reduce_sum(torch::Tensor& t) {
  TORCH_CHECK(t.is_contiguous(), "all_reduce_sum: the tensor must be contiguous");
  std::vector<at::Tensor> buf{t};
  impl_->run("all-reduce", [&](auto& pg) { return pg.allreduce(buf, c10d::AllreduceOptions()); });
}

torch::Tensor Group::all_gather(const torch::Tensor& t) {
  std::vector<at::Tensor> in{t.contiguous()};
  auto& out = impl_->gather_out;
  const bool reuse = out.size() == 1 && static_cast<int>(out[0].size()) == size() && out[0][0].sizes() == t.sizes() &&
                     out[0][0].scalar_type() == t.scalar_type() && out[0][0].device() == t.device();
  if (!reuse) {
    out.assign(1, {});
    for (int r = 0; r < size(); ++r) out[0].push_back(torch::empty_like(in[0]));
  }
  impl_->run("all-gather", [&](auto& pg) { return pg.allgather(out, in, c10d::AllgatherOptions()); });
  return torch::cat(out[0], 0);
}

void Group::barrier() {
  impl_->run("barrier", [&](auto& pg) { return pg.barrier(c10d::BarrierOptions()); });
}

}  // namespace hrssm::dist
