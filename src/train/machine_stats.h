// What a log row says about the machine: the process's memory and CPU use, the replay's bytes,
// the CUDA caching allocator's memory, and where the wall time of the interval went (env
// stepping, acting, training, evaluation, checkpointing). Names carry a `machine/` or `time/`
// prefix (docs/commands.md lists them).
#pragma once

#include <torch/torch.h>

#include <array>
#include <chrono>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace hrssm::train {

using NamedValues = std::vector<std::pair<std::string, double>>;

// VmRSS and VmHWM of /proc/self/status in bytes (0 where the file or the line is missing).
struct ProcessMemory {
  int64_t rss_bytes = 0;
  int64_t peak_rss_bytes = 0;
};
ProcessMemory process_memory();

// User + system CPU seconds of the whole process (every thread) so far.
double process_cpu_seconds();

// CPU use as percent of one core over the interval since the last sample (or construction):
// 100 is one busy core, 400 four.
class CpuMeter {
 public:
  CpuMeter();
  double sample_percent();

 private:
  std::chrono::steady_clock::time_point last_wall_;
  double last_cpu_;
};

// The CUDA caching allocator's counters of one device; all zero without CUDA (a CPU LibTorch
// or a CPU device).
struct CudaMemory {
  bool available = false;
  int64_t allocated_bytes = 0;
  int64_t reserved_bytes = 0;
  int64_t peak_allocated_bytes = 0;
};
CudaMemory cuda_memory(const torch::Device& device);

// Wall-clock seconds per part of the training loop since the last take().
enum class Section { kEnv, kAct, kTrain, kEval, kCheckpoint };
inline constexpr int kSectionCount = 5;

class SectionTimers {
 public:
  using Clock = std::chrono::steady_clock;
  SectionTimers();

  // Adds the time from its construction to its end to `section`.
  class Scope {
   public:
    Scope(SectionTimers& timers, Section section) : timers_(timers), section_(section), start_(Clock::now()) {}
    ~Scope() { timers_.add(section_, std::chrono::duration<double>(Clock::now() - start_).count()); }
    Scope(const Scope&) = delete;
    Scope& operator=(const Scope&) = delete;

   private:
    SectionTimers& timers_;
    Section section_;
    Clock::time_point start_;
  };
  Scope scope(Section section) { return Scope(*this, section); }

  void add(Section section, double seconds) { seconds_[static_cast<int>(section)] += seconds; }
  double seconds(Section section) const { return seconds_[static_cast<int>(section)]; }

  // time/<section>_seconds for every section, time/other_seconds (the rest of the interval) and
  // time/interval_seconds (the wall time since the last take()); then starts a new interval.
  NamedValues take();

 private:
  std::array<double, kSectionCount> seconds_{};
  Clock::time_point interval_start_;
};

// The machine/ values of one log row: machine/rss_mib, machine/peak_rss_mib,
// machine/cpu_percent (since the previous row), machine/replay_mib and, on a CUDA device,
// machine/cuda_allocated_mib, machine/cuda_reserved_mib, machine/cuda_peak_allocated_mib.
class MachineStats {
 public:
  explicit MachineStats(torch::Device device) : device_(device) {}
  NamedValues sample(int64_t replay_bytes);

 private:
  torch::Device device_;
  CpuMeter cpu_;
};

}  // namespace hrssm::train
