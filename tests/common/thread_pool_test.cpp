// hrssm::ThreadPool: every item runs exactly once, item i on worker i % size(), results land
// where the items write them, exceptions reach the caller, and the pool is reusable.
#include "common/thread_pool.h"

#include <gtest/gtest.h>

#include <atomic>
#include <map>
#include <set>
#include <stdexcept>
#include <thread>
#include <vector>

namespace hrssm {
namespace {

std::vector<int> run_counts(ThreadPool& pool, int n) {
  std::vector<std::atomic<int>> counts(n);
  pool.parallel_for(n, [&](int i) { counts[i].fetch_add(1); });
  std::vector<int> out(n);
  for (int i = 0; i < n; ++i) out[i] = counts[i].load();
  return out;
}

TEST(ThreadPool, SizeIsAtLeastOne) {
  EXPECT_EQ(ThreadPool(4).size(), 4);
  EXPECT_EQ(ThreadPool(1).size(), 1);
  EXPECT_EQ(ThreadPool(0).size(), 1);
  EXPECT_EQ(ThreadPool(-3).size(), 1);
}

TEST(ThreadPool, EveryItemRunsExactlyOnce) {
  for (int threads : {1, 2, 3, 8}) {
    ThreadPool pool(threads);
    for (int n : {0, 1, 2, 7, 8, 9, 1000}) EXPECT_EQ(run_counts(pool, n), std::vector<int>(n, 1)) << threads << " " << n;
  }
}

TEST(ThreadPool, ResultsLandAtTheirIndex) {
  ThreadPool pool(4);
  std::vector<long> squares(257, -1);
  pool.parallel_for(257, [&](int i) { squares[i] = static_cast<long>(i) * i; });
  for (int i = 0; i < 257; ++i) EXPECT_EQ(squares[i], static_cast<long>(i) * i);
}

TEST(ThreadPool, ItemIRunsOnWorkerIModSizeAndItemZeroOnTheCaller) {
  const int threads = 3, n = 30;
  ThreadPool pool(threads);
  std::vector<std::thread::id> ran_on(n);
  for (int round = 0; round < 2; ++round) {
    std::vector<std::thread::id> now(n);
    pool.parallel_for(n, [&](int i) { now[i] = std::this_thread::get_id(); });
    if (round == 1) {
      EXPECT_EQ(now, ran_on);  // the same thread per item every time
    }
    ran_on = now;
  }
  std::map<std::thread::id, std::set<int>> residues;
  for (int i = 0; i < n; ++i) residues[ran_on[i]].insert(i % threads);
  EXPECT_EQ(residues.size(), static_cast<size_t>(threads));
  for (const auto& [id, r] : residues) EXPECT_EQ(r.size(), 1u);
  EXPECT_EQ(ran_on[0], std::this_thread::get_id());
}

TEST(ThreadPool, ItemsRunConcurrentlyOnSeveralThreads) {
  ThreadPool pool(2);
  std::atomic<int> arrived{0};
  // Each item waits until both have started: this only finishes when they overlap.
  pool.parallel_for(2, [&](int) {
    arrived.fetch_add(1);
    while (arrived.load() < 2) std::this_thread::yield();
  });
  EXPECT_EQ(arrived.load(), 2);
}

// A throwing item ends its own worker's share; the other workers' items all run before the
// exception reaches the caller.
TEST(ThreadPool, AnExceptionReachesTheCallerAfterTheOtherWorkersFinish) {
  const int threads = 3, n = 12;
  for (int thrower : {0, 5}) {  // on the calling thread, on a worker
    ThreadPool pool(threads);
    std::vector<std::atomic<int>> ran(n);
    EXPECT_THROW(pool.parallel_for(n,
                                   [&](int i) {
                                     if (i == thrower) throw std::runtime_error("item failed");
                                     ran[i].store(1);
                                   }),
                 std::runtime_error);
    for (int i = 0; i < n; ++i) {
      if (i % threads == thrower % threads) continue;  // the thrower's own share
      EXPECT_EQ(ran[i].load(), 1) << "thrower " << thrower << " item " << i;
    }
    EXPECT_EQ(ran[thrower].load(), 0);
    EXPECT_EQ(run_counts(pool, n), std::vector<int>(n, 1));  // still usable
  }
}

TEST(ThreadPool, ExceptionOnTheSingleThreadPoolPropagates) {
  ThreadPool pool(1);
  EXPECT_THROW(pool.parallel_for(3, [](int i) { if (i == 1) throw std::logic_error("x"); }), std::logic_error);
}

TEST(ThreadPool, ManyConsecutiveLoopsSumCorrectly) {
  ThreadPool pool(4);
  std::atomic<long> total{0};
  for (int round = 0; round < 200; ++round) pool.parallel_for(50, [&](int i) { total.fetch_add(i); });
  EXPECT_EQ(total.load(), 200L * (49 * 50 / 2));
}

}  // namespace
}  // namespace hrssm
