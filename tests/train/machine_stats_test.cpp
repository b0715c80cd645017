#include "train/machine_stats.h"

#include <gtest/gtest.h>

#include <time.h>

#include <chrono>
#include <cstring>
#include <memory>
#include <thread>

namespace hrssm::train {
namespace {

constexpr int64_t kMiB = int64_t{1} << 20;

double thread_cpu_seconds() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

double value_of(const NamedValues& values, const std::string& name) {
  for (const auto& [n, v] : values)
    if (n == name) return v;
  ADD_FAILURE() << "no " << name;
  return -1.0;
}

TEST(MachineStats, RssGrowsBy64MiBWhenTouched) {
  const ProcessMemory before = process_memory();
  ASSERT_GT(before.rss_bytes, 0);
  const int64_t n = 64 * kMiB;
  std::unique_ptr<char[]> block(new char[n]);
  std::memset(block.get(), 1, n);  // every page written: resident
  const ProcessMemory after = process_memory();
  EXPECT_GE(after.rss_bytes - before.rss_bytes, 60 * kMiB);
  EXPECT_GE(after.peak_rss_bytes, after.rss_bytes);
  EXPECT_GE(after.peak_rss_bytes, before.peak_rss_bytes);
  volatile char sink = block[n / 2];
  (void)sink;
}

TEST(MachineStats, CpuPercentOfABusyLoopIsItsCpuTimeOverWallTime) {
  CpuMeter meter;
  const auto wall_start = std::chrono::steady_clock::now();
  const double cpu_start = thread_cpu_seconds();
  volatile double x = 0.0;
  while (thread_cpu_seconds() - cpu_start < 0.3) x = x + 1.0;  // 0.3 s of this thread's CPU
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  const double busy_percent = 100.0 * (thread_cpu_seconds() - cpu_start) / wall;
  const double percent = meter.sample_percent();
  // One busy thread: 100 % of a core on an idle machine, less when other processes share it;
  // the meter (the whole process, getrusage) sees that thread's share within a few percent.
  EXPECT_NEAR(percent, busy_percent, 10.0);
  EXPECT_LE(percent, 110.0);
  EXPECT_GT(percent, 5.0);
  // A sleeping interval is close to 0 %.
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  EXPECT_LT(meter.sample_percent(), 10.0);
}

TEST(MachineStats, SectionTimersSumToTheWallTimeTheyCover) {
  SectionTimers timers;
  const auto start = SectionTimers::Clock::now();
  {
    auto t = timers.scope(Section::kEnv);
    std::this_thread::sleep_for(std::chrono::milliseconds(40));
  }
  {
    auto t = timers.scope(Section::kTrain);
    std::this_thread::sleep_for(std::chrono::milliseconds(60));
  }
  {
    auto t = timers.scope(Section::kCheckpoint);
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  const double covered = std::chrono::duration<double>(SectionTimers::Clock::now() - start).count();
  const double sections = timers.seconds(Section::kEnv) + timers.seconds(Section::kTrain) +
                          timers.seconds(Section::kCheckpoint);
  EXPECT_NEAR(sections, covered, 2e-3);
  EXPECT_GE(timers.seconds(Section::kEnv), 0.040);
  EXPECT_GE(timers.seconds(Section::kTrain), 0.060);
  EXPECT_EQ(timers.seconds(Section::kAct), 0.0);
  std::this_thread::sleep_for(std::chrono::milliseconds(30));  // outside every section
  const double train = timers.seconds(Section::kTrain);
  const NamedValues row = timers.take();
  ASSERT_EQ(row.size(), 7u);
  double sum = 0.0;
  for (const auto& [name, v] : row)
    if (name != "time/interval_seconds") sum += v;
  EXPECT_NEAR(sum, value_of(row, "time/interval_seconds"), 1e-9);
  EXPECT_GE(value_of(row, "time/other_seconds"), 0.030);
  EXPECT_EQ(value_of(row, "time/train_seconds"), train);
  EXPECT_EQ(timers.seconds(Section::kTrain), 0.0);  // taken, then zeroed
  // The next interval starts at the take.
  EXPECT_LT(value_of(timers.take(), "time/interval_seconds"), 0.01);
}

TEST(MachineStats, SampleOnTheCpuNamesMemoryCpuAndReplay) {
  MachineStats stats(torch::kCPU);
  const NamedValues row = stats.sample(3 * kMiB / 2);
  ASSERT_EQ(row.size(), 4u);  // no CUDA figures on a CPU device
  EXPECT_DOUBLE_EQ(value_of(row, "machine/replay_mib"), 1.5);
  EXPECT_GT(value_of(row, "machine/rss_mib"), 1.0);
  EXPECT_GE(value_of(row, "machine/peak_rss_mib"), value_of(row, "machine/rss_mib"));
  EXPECT_GE(value_of(row, "machine/cpu_percent"), 0.0);
  EXPECT_FALSE(cuda_memory(torch::kCPU).available);
}

}  // namespace
}  // namespace hrssm::train
