// train::Collective: with one process every call hands its argument back; over a Gloo group of
// three ranks (threads of this process on 127.0.0.1) sums, maxima, the stop agreement and the
// averaged log means are those of all ranks, and ranks that logged different names are refused.
#include "train/collective.h"

#include <gtest/gtest.h>

#include <chrono>
#include <functional>
#include <future>
#include <stdexcept>
#include <string>
#include <vector>

#include "dist/group.h"
#include "dist/port.h"

namespace hrssm::train {
namespace {

// Runs body(collective) on ranks 0..world-1, one thread each; rethrows the first failure.
void on_ranks(int world, const std::function<void(Collective&)>& body) {
  const int port = dist::free_loopback_port();
  std::vector<std::future<void>> ranks;
  for (int r = 0; r < world; ++r)
    ranks.push_back(std::async(std::launch::async, [=] {
      dist::GroupOptions o;
      o.rank = r;
      o.world_size = world;
      o.master_port = port;
      o.backend = "gloo";
      o.connect_timeout = std::chrono::milliseconds(20000);
      o.timeout = std::chrono::milliseconds(60000);
      auto group = dist::Group::connect(o);
      auto collective = make_collective(group.get(), torch::kCPU);
      body(*collective);
    }));
  for (auto& f : ranks) f.get();
}

TEST(Collective, OneProcessHandsEveryValueBack) {
  const auto one = make_collective(nullptr, torch::kCPU);
  EXPECT_EQ(one->size(), 1);
  EXPECT_EQ(one->rank(), 0);
  EXPECT_EQ(one->sum({1.5, -2.0, 1e300}), (std::vector<double>{1.5, -2.0, 1e300}));
  EXPECT_TRUE(one->sum({}).empty());
  EXPECT_EQ(one->max(-7), -7);
  EXPECT_TRUE(one->any(true));
  EXPECT_FALSE(one->any(false));
  one->barrier();
  Logger logger("", /*tensorboard=*/false);
  logger.scalar("loss", 0.1);
  logger.scalar("loss", 0.2);
  one->average_logged(logger);
  logger.write(1);
  // The mean of this process alone, bit for bit.
  EXPECT_EQ(logger.last().at("loss"), (0.1 + 0.2) / 2);
}

TEST(Collective, ThreeRanksSumMaxAndAgree) {
  on_ranks(3, [](Collective& c) {
    EXPECT_EQ(c.size(), 3);
    const double r = c.rank();
    EXPECT_EQ(c.sum({r, 10 * r, 1.0}), (std::vector<double>{0 + 1 + 2, 0 + 10 + 20, 3.0}));
    EXPECT_EQ(c.max(100 - 10 * c.rank()), 100);
    EXPECT_EQ(c.max(c.rank() == 1 ? 5000 : 0), 5000);
    EXPECT_TRUE(c.any(c.rank() == 2));  // one rank's stop request stops every rank
    EXPECT_FALSE(c.any(false));
    c.barrier();
  });
}

TEST(Collective, ThreeRanksAverageTheirLogMeans) {
  on_ranks(3, [](Collective& c) {
    Logger logger("", /*tensorboard=*/false);
    logger.scalar("loss", 1.0 + c.rank());      // 1, 2, 3
    logger.scalar("return", 10.0 * c.rank());   // 0, 10, 20
    c.average_logged(logger);
    logger.write(1);
    EXPECT_DOUBLE_EQ(logger.last().at("loss"), 2.0);
    EXPECT_DOUBLE_EQ(logger.last().at("return"), 10.0);
  });
}

TEST(Collective, RanksThatLoggedDifferentNamesAreRefused) {
  on_ranks(2, [](Collective& c) {
    Logger logger("", /*tensorboard=*/false);
    logger.scalar(c.rank() == 0 ? "loss" : "lost", 1.0);
    EXPECT_THROW(c.average_logged(logger), std::logic_error);
  });
}

}  // namespace
}  // namespace hrssm::train
