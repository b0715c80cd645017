// Data-parallel training on c10d/Gloo (src/dist/), two ranks as two threads of this process on
// 127.0.0.1: rendezvous errors, the collectives, gradient averaging against a single process
// with the global batch, and whole agents staying bit-identical across ranks.
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <functional>
#include <future>
#include <mutex>
#include <thread>

#include "agent/agent.h"
#include "dist/port.h"
#include "common/config.h"
#include "dist/grad_sync.h"
#include "dist/group.h"
#include "nn/grad.h"
#include "world/types.h"

namespace hrssm::dist {
namespace {

using Clock = std::chrono::steady_clock;

GroupOptions options(int rank, int world, int port, double connect_seconds = 20) {
  GroupOptions o;
  o.rank = rank;
  o.world_size = world;
  o.master_addr = "127.0.0.1";
  o.master_port = port;
  o.backend = "gloo";
  o.connect_timeout = std::chrono::milliseconds(static_cast<int64_t>(connect_seconds * 1000));
  o.timeout = std::chrono::milliseconds(60000);
  return o;
}

// Runs body(group) on ranks 0..world-1, one thread each; rethrows the first failure.
void on_ranks(int world, const std::function<void(Group&)>& body) {
  const int port = dist::free_loopback_port();
  std::vector<std::future<void>> ranks;
  for (int r = 0; r < world; ++r)
    ranks.push_back(std::async(std::launch::async, [=] {
      auto group = Group::connect(options(r, world, port));
      body(*group);
    }));
  for (auto& f : ranks) f.get();
}

double seconds_since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

TEST(DistRendezvous, PortInUseIsAClearErrorAtOnce) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ASSERT_EQ(::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr), 0);
  ASSERT_EQ(::listen(fd, 1), 0);
  socklen_t len = sizeof addr;
  ::getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &len);
  const int port = ntohs(addr.sin_port);
  const auto start = Clock::now();
  try {
    Group::connect(options(0, 2, port, 5));
    ADD_FAILURE() << "rank 0 hosted a store on a port in use";
  } catch (const DistError& e) {
    EXPECT_NE(std::string(e.what()).find("cannot host the rendezvous store on 127.0.0.1:" + std::to_string(port)),
              std::string::npos)
        << e.what();
  }
  EXPECT_LT(seconds_since(start), 5.0);
  ::close(fd);
}

TEST(DistRendezvous, UnreachableMasterTimesOutWithAMessage) {
  const int port = dist::free_loopback_port();  // nobody listens there
  const auto start = Clock::now();
  try {
    Group::connect(options(1, 2, port, 1.5));
    ADD_FAILURE() << "rank 1 connected to nothing";
  } catch (const DistError& e) {
    EXPECT_NE(std::string(e.what()).find("rank 1 cannot reach the rendezvous store of rank 0 at 127.0.0.1"),
              std::string::npos)
        << e.what();
  }
  EXPECT_LT(seconds_since(start), 15.0);  // refused or timed out, never a hang
}

TEST(DistRendezvous, WorldSizeMismatchIsNamedOnBothSides) {
  const int port = dist::free_loopback_port();
  const auto start = Clock::now();
  // The message of the DistError that connecting rank `rank` of `world` gives.
  auto error_of = [port](int rank, int world) {
    return std::async(std::launch::async, [=]() -> std::string {
      try {
        Group::connect(options(rank, world, port, 3));
      } catch (const DistError& e) {
        return e.what();
      }
      return "connected";
    });
  };
  auto zero = error_of(0, 2);
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  auto one = error_of(1, 3);
  const std::string m1 = one.get(), m0 = zero.get();
  EXPECT_NE(m1.find("world size mismatch: rank 1 was started with world size 3, rank 0 with 2"), std::string::npos) << m1;
  EXPECT_NE(m0.find("rank 0: world size mismatch: rank 1 was started with world size 3"), std::string::npos) << m0;
  EXPECT_LT(seconds_since(start), 15.0);
}

TEST(DistGroup, BroadcastAllReduceAllGather) {
  on_ranks(2, [](Group& g) {
    const float r = static_cast<float>(g.rank());
    torch::Tensor a = torch::full({3, 2}, r + 1.f), b = torch::full({4}, 10.f * (r + 1.f));
    torch::Tensor i = torch::full({2}, static_cast<int64_t>(7 + g.rank()), torch::kInt64);
    g.broadcast({a, b, i});  // rank 0's values everywhere, two dtypes
    EXPECT_TRUE(torch::equal(a, torch::full({3, 2}, 1.f)));
    EXPECT_TRUE(torch::equal(b, torch::full({4}, 10.f)));
    EXPECT_TRUE(torch::equal(i, torch::full({2}, int64_t{7})));
    torch::Tensor s = torch::tensor({r, 2.f * r + 1.f});
    g.all_reduce_sum(s);
    EXPECT_TRUE(torch::equal(s, torch::tensor({1.f, 4.f})));
    for (int k = 0; k < 2; ++k) {  // the second call reuses the output buffers
      const torch::Tensor all = g.all_gather(torch::full({2, 3}, r + k));
      ASSERT_EQ(all.sizes(), (std::vector<int64_t>{4, 3}));
      EXPECT_TRUE(torch::equal(all, torch::cat({torch::full({2, 3}, 0.f + k), torch::full({2, 3}, 1.f + k)})));
    }
    g.barrier();
  });
}

// A two-layer MLP and its mean squared error on rows of (x, y).
struct Mlp {
  torch::nn::Sequential net{torch::nn::Linear(5, 16), torch::nn::Tanh(), torch::nn::Linear(16, 3)};
  std::unique_ptr<torch::optim::Adam> opt;
  Mlp() { opt = std::make_unique<torch::optim::Adam>(net->parameters(), torch::optim::AdamOptions(1e-2)); }
  torch::Tensor loss(const torch::Tensor& x, const torch::Tensor& y) { return (net->forward(x) - y).pow(2).mean(); }
  // What WorldModel::optimize does: backward, average over ranks, clip, Adam.
  void step(const torch::Tensor& x, const torch::Tensor& y, GradAverager* sync) {
    opt->zero_grad();
    const torch::Tensor l = loss(x, y);
    l.backward();
    if (sync) sync->average(l);
    nn::clip_grad_norm(net->parameters(), 0.5);  // small: clipping is active, on the averaged gradient
    opt->step();
  }
  torch::Tensor flat() {
    std::vector<torch::Tensor> ps;
    for (const auto& p : net->parameters()) ps.push_back(p.detach().reshape({-1}));
    return torch::cat(ps);
  }
};

TEST(DistGradAverager, TwoRanksWithHalfBatchesEqualOneProcessWithTheGlobalBatch) {
  torch::manual_seed(3);
  const torch::Tensor x = torch::randn({8, 5}), y = torch::randn({8, 3});
  constexpr int kSteps = 5;
  torch::manual_seed(11);
  Mlp single;
  const torch::Tensor initial = single.flat().clone();
  for (int k = 0; k < kSteps; ++k) single.step(x, y, nullptr);
  const torch::Tensor expected = single.flat();
  ASSERT_FALSE(torch::allclose(expected, initial));  // it trained

  std::vector<torch::Tensor> results(2);
  std::mutex init;
  on_ranks(2, [&](Group& g) {
    std::unique_ptr<Mlp> m;
    {
      std::lock_guard<std::mutex> lock(init);  // torch's generator is shared by the threads
      torch::manual_seed(100 + g.rank());      // different weights: the broadcast must fix them
      m = std::make_unique<Mlp>();
    }
    {
      torch::NoGradGuard no_grad;
      if (g.rank() == 0) {
        auto ps = m->net->parameters();
        int64_t off = 0;
        for (auto& p : ps) {
          p.copy_(initial.narrow(0, off, p.numel()).view_as(p));
          off += p.numel();
        }
      }
    }
    g.broadcast(m->net->parameters());
    // 128-byte buckets: several all-reduce calls, each parameter whole in one bucket.
    GradAverager sync(g, m->net->parameters(), 128);
    EXPECT_GT(sync.buckets(), 1u);
    const torch::Tensor xs = x.narrow(0, 4 * g.rank(), 4), ys = y.narrow(0, 4 * g.rank(), 4);
    for (int k = 0; k < kSteps; ++k) m->step(xs, ys, &sync);
    results[g.rank()] = m->flat();
    // Bit-identical on both ranks, checked by an all-gather of a checksum.
    const torch::Tensor sums = g.all_gather(m->flat().to(torch::kFloat64).sum().reshape({1}));
    EXPECT_EQ(sums[0].item<double>(), sums[1].item<double>());
  });
  EXPECT_TRUE(torch::equal(results[0], results[1]));
  EXPECT_TRUE(torch::allclose(results[0], expected, 1e-5, 1e-6))
      << "max difference " << (results[0] - expected).abs().max().item<float>();
}

TEST(DistGradAverager, CarriesTheMeanScalarAndANaNOnOneRankReachesAll) {
  on_ranks(2, [](Group& g) {
    torch::Tensor p = torch::zeros({3}, torch::requires_grad());
    GradAverager sync(g, {p}, 1 << 20);
    p.mutable_grad() = torch::full({3}, g.rank() == 0 ? 1.f : 3.f);
    const torch::Tensor mean = sync.average(torch::tensor(g.rank() == 0 ? 2.f : 4.f));
    EXPECT_FLOAT_EQ(mean.item<float>(), 3.f);
    EXPECT_TRUE(torch::equal(p.grad(), torch::full({3}, 2.f)));
    // The .grad now aliases the bucket; a later step accumulates and averages there.
    p.mutable_grad().zero_();
    p.mutable_grad().add_(g.rank() == 0 ? 4.f : 0.f);
    const torch::Tensor nan = sync.average(torch::tensor(g.rank() == 1 ? NAN : 1.f));
    EXPECT_TRUE(torch::equal(p.grad(), torch::full({3}, 2.f)));
    EXPECT_FALSE(nn::all_finite({nan}));  // every rank sees it, so every rank skips the step
  });
}

// A channels-last parameter (the encoder's conv kernels) gets a gradient in its own layout, with
// the values of the logical elements averaged, and keeps it across steps.
TEST(DistGradAverager, AChannelsLastParameterKeepsItsLayoutAndItsValues) {
  on_ranks(2, [](Group& g) {
    torch::Tensor p = torch::zeros({2, 3, 2, 2}).contiguous(torch::MemoryFormat::ChannelsLast).requires_grad_();
    torch::Tensor q = torch::zeros({5}, torch::requires_grad());
    GradAverager sync(g, {q, p}, 1 << 20);
    const torch::Tensor logical = torch::arange(24, torch::kFloat).view({2, 3, 2, 2});
    p.mutable_grad() = logical * (g.rank() == 0 ? 1.0 : 3.0);  // contiguous, as a plain backward gives
    q.mutable_grad() = torch::ones({5});
    sync.average(torch::tensor(1.f));
    EXPECT_TRUE(torch::equal(p.grad(), logical * 2.0));
    EXPECT_EQ(p.grad().strides(), p.strides());
    EXPECT_TRUE(torch::equal(q.grad(), torch::ones({5})));
    // Backward accumulating into the alias (the next step) keeps it, and the average is in place.
    const torch::Tensor before = p.grad();
    (p * logical).sum().backward();
    EXPECT_EQ(p.grad().data_ptr(), before.data_ptr());
    sync.average(torch::tensor(1.f));
    EXPECT_TRUE(torch::equal(p.grad(), logical * 3.0));
  });
}

// zero_grad between steps keeps each .grad the bucket's memory (LibTorch 2.x's
// Optimizer::zero_grad sets gradients to None, so backward would allocate new ones every step).
TEST(DistGradAverager, ZeroGradKeepsTheGradientsInTheirBuckets) {
  on_ranks(2, [](Group& g) {
    torch::Tensor p = torch::ones({4}, torch::requires_grad());
    torch::Tensor q = torch::ones({2, 3}, torch::requires_grad());
    GradAverager sync(g, {p, q}, 1 << 20);
    torch::optim::SGD opt({p, q}, torch::optim::SGDOptions(0.1));
    const double r = g.rank();
    (p.sum() * (r + 1) + q.sum()).backward();
    sync.average(torch::tensor(0.f));
    const void* p_memory = p.grad().data_ptr();
    const void* q_memory = q.grad().data_ptr();
    for (int step = 0; step < 3; ++step) {
      zero_grad(opt, &sync);
      EXPECT_EQ(p.grad().data_ptr(), p_memory);
      EXPECT_TRUE(torch::equal(p.grad(), torch::zeros({4})));
      EXPECT_TRUE(torch::equal(q.grad(), torch::zeros({2, 3})));
      (p.sum() * (r + 1) * (step + 1) + (q * q).sum()).backward();
      EXPECT_EQ(p.grad().data_ptr(), p_memory);  // accumulated into the bucket, nothing allocated
      EXPECT_EQ(q.grad().data_ptr(), q_memory);
      sync.average(torch::tensor(0.f));
      EXPECT_TRUE(torch::equal(p.grad(), torch::full({4}, 1.5 * (step + 1))));  // mean of 1 and 2, times step + 1
      EXPECT_TRUE(torch::equal(q.grad(), 2 * q.detach()));
    }
  });
}

TEST(DistGradAverager, ZeroGradWithoutASyncIsTheOptimisersOwn) {
  torch::Tensor p = torch::ones({3}, torch::requires_grad());
  torch::optim::SGD opt({p}, torch::optim::SGDOptions(0.1));
  (p * 2).sum().backward();
  zero_grad(opt, nullptr);
  // LibTorch 1.13 zeroes in place, 2.x sets to None: either way no gradient is left.
  EXPECT_TRUE(!p.grad().defined() || torch::equal(p.grad(), torch::zeros({3})));
}

// The backend for "auto" and the refusals of "nccl", on a described machine (any build).
BackendPlace place(bool nccl_built, bool cuda, int ranks, int gpus) {
  BackendPlace p;
  p.nccl_built = nccl_built;
  p.cuda_device = cuda;
  p.ranks_per_machine = ranks;
  p.cuda_devices = gpus;
  p.device = cuda ? "cuda:0" : "cpu";
  return p;
}

TEST(DistBackend, AutoIsGlooWhenRanksOutnumberTheGpus) {
  EXPECT_EQ(choose_backend("auto", place(true, true, 2, 1)), "gloo");
  EXPECT_EQ(choose_backend("auto", place(true, true, 3, 2)), "gloo");
  EXPECT_EQ(choose_backend("auto", place(true, true, 2, 2)), "nccl");
  EXPECT_EQ(choose_backend("auto", place(true, true, 1, 1)), "nccl");
  EXPECT_EQ(choose_backend("auto", place(true, true, 2, 8)), "nccl");
  EXPECT_EQ(choose_backend("auto", place(false, true, 2, 2)), "gloo");  // a build without NCCL
  EXPECT_EQ(choose_backend("auto", place(true, false, 2, 0)), "gloo");  // CPU tensors
  EXPECT_EQ(choose_backend("gloo", place(true, true, 1, 1)), "gloo");
}

TEST(DistBackend, NcclIsRefusedWhereItCannotWork) {
  EXPECT_EQ(choose_backend("nccl", place(true, true, 2, 2)), "nccl");
  try {
    choose_backend("nccl", place(true, true, 2, 1));
    FAIL() << "two NCCL ranks on one GPU were accepted";
  } catch (const DistError& e) {
    EXPECT_NE(std::string(e.what()).find("one GPU per rank: 2 ranks on this machine, 1 GPU(s)"), std::string::npos)
        << e.what();
  }
  EXPECT_THROW(choose_backend("nccl", place(false, true, 1, 1)), DistError);
  EXPECT_THROW(choose_backend("nccl", place(true, false, 1, 0)), DistError);
  EXPECT_THROW(choose_backend("mpi", place(true, true, 1, 1)), DistError);
}

TEST(DistBackend, ThisCpuProcessResolvesAutoToGloo) {
  EXPECT_EQ(resolve_backend("auto", torch::kCPU, 2), "gloo");
  EXPECT_EQ(resolve_backend("gloo", torch::kCPU, 4), "gloo");
  EXPECT_THROW(resolve_backend("nccl", torch::kCPU, 2), DistError);
}

TEST(DistBackend, RanksOnThisMachineReadTorchrunsLocalWorldSize) {
  const char* saved = std::getenv("LOCAL_WORLD_SIZE");
  const std::string keep = saved ? saved : "";
  ::unsetenv("LOCAL_WORLD_SIZE");
  EXPECT_EQ(ranks_on_this_machine(4), 4);  // hrssm train --nproc: every rank here
  ::setenv("LOCAL_WORLD_SIZE", "2", 1);
  EXPECT_EQ(ranks_on_this_machine(8), 2);  // 8 ranks, 2 of them on this machine
  ::setenv("LOCAL_WORLD_SIZE", "two", 1);
  EXPECT_EQ(ranks_on_this_machine(3), 3);  // not a number: all of them
  if (saved)
    ::setenv("LOCAL_WORLD_SIZE", keep.c_str(), 1);
  else
    ::unsetenv("LOCAL_WORLD_SIZE");
}

Config agent_config() { return Config::load({"debug"}, {"agent=hrssm", "size=[16, 16]", "patch_size=4"}); }

TEST(DistAgent, TwoRanksStayBitIdenticalAfterGradientSteps) {
  constexpr int kSteps = 3;
  std::vector<std::unique_ptr<agent::Agent>> agents(2);
  for (int r = 0; r < 2; ++r) {
    Config c = agent_config();
    c.set("seed", static_cast<int64_t>(r));  // different initial weights per rank
    agents[r] = agent::make_agent(c, 1, torch::kCPU);
  }
  std::vector<double> checksums(2);
  on_ranks(2, [&](Group& g) {
    agent::Agent& a = *agents[g.rank()];
    a.set_gradient_sync(&g, 1 << 16);
    a.broadcast_parameters(g);
    // Each rank its own data (a data-parallel shard), as in training.
    const world::Batch batch = world::synthetic_batch(2, 8, 1, 16, 40 + g.rank());
    for (int k = 0; k < kSteps; ++k) {
      a.train(batch);
      EXPECT_TRUE(a.nonfinite().empty());
    }
    double sum = 0;
    for (const auto& [name, m] : a.checkpoint_modules()) {
      for (const auto& p : m->parameters()) sum += p.detach().to(torch::kFloat64).sum().item<double>();
      for (const auto& b : m->buffers()) sum += b.detach().to(torch::kFloat64).sum().item<double>();
    }
    const torch::Tensor all = g.all_gather(torch::tensor({sum}, torch::kFloat64));
    EXPECT_EQ(all[0].item<double>(), all[1].item<double>());
    checksums[g.rank()] = sum;
  });
  // Every tensor of the two agents (EMA targets, slow critic, return normaliser included).
  for (size_t m = 0; m < 2; ++m) {
    auto pa = agents[0]->checkpoint_modules()[m].second->named_parameters();
    auto pb = agents[1]->checkpoint_modules()[m].second->named_parameters();
    for (const auto& item : pa) EXPECT_TRUE(torch::equal(item.value(), pb[item.key()])) << item.key();
    auto ba = agents[0]->checkpoint_modules()[m].second->named_buffers();
    auto bb = agents[1]->checkpoint_modules()[m].second->named_buffers();
    for (const auto& item : ba) EXPECT_TRUE(torch::equal(item.value(), bb[item.key()])) << item.key();
  }
  // And the optimiser moments (torch keys an optimiser's state by its parameter's TensorImpl).
  auto key = [](const torch::Tensor& p) { return c10::guts::to_string(p.unsafeGetTensorImpl()); };
  for (size_t o = 0; o < 3; ++o) {
    torch::optim::Optimizer& oa = *agents[0]->checkpoint_optimizers()[o].second;
    torch::optim::Optimizer& ob = *agents[1]->checkpoint_optimizers()[o].second;
    const auto& pa = oa.param_groups()[0].params();
    const auto& pb = ob.param_groups()[0].params();
    ASSERT_EQ(pa.size(), pb.size());
    for (size_t i = 0; i < pa.size(); ++i) {
      const auto& a = static_cast<const torch::optim::AdamParamState&>(*oa.state().at(key(pa[i])));
      const auto& b = static_cast<const torch::optim::AdamParamState&>(*ob.state().at(key(pb[i])));
      EXPECT_EQ(a.step(), kSteps);
      EXPECT_TRUE(torch::equal(a.exp_avg(), b.exp_avg()));
      EXPECT_TRUE(torch::equal(a.exp_avg_sq(), b.exp_avg_sq()));
    }
  }
  EXPECT_NE(checksums[0], 0.0);
}

TEST(DistAgent, ReturnNormaliserTakesQuantilesOverAllRanks) {
  const torch::Tensor r0 = torch::arange(0, 10, torch::kFloat32), r1 = torch::arange(100, 110, torch::kFloat32);
  agent::ReturnNormalizer single;
  single->update(torch::cat({r0, r1}));
  std::vector<torch::Tensor> values(2);
  on_ranks(2, [&](Group& g) {
    agent::ReturnNormalizer n;
    n->set_group(&g);
    n->update(g.rank() == 0 ? r0 : r1);
    values[g.rank()] = n->values().clone();
  });
  EXPECT_TRUE(torch::equal(values[0], values[1]));
  EXPECT_TRUE(torch::allclose(values[0], single->values()));
  EXPECT_GT(values[0][1].item<float>(), 0.5f);  // the 95th percentile saw rank 1's large returns
}

}  // namespace
}  // namespace hrssm::dist
