#include "train/machine_stats.h"

#include <sys/resource.h>

#include <fstream>
#include <sstream>

#ifdef HRSSM_TORCH_CUDA
#include <c10/cuda/CUDACachingAllocator.h>
#endif

namespace hrssm::train {
namespace {

constexpr double kMiB = 1024.0 * 1024.0;

const char* section_name(int section) {
  static const char* const names[kSectionCount] = {"env", "act", "train", "eval", "checkpoint"};
  return names[section];
}

// "VmRSS:   123456 kB" -> 123456 * 1024.
int64_t status_kib_line(const std::string& line) {
  std::istringstream in(line.substr(line.find(':') + 1));
  int64_t kib = 0;
  in >> kib;
  return kib * 1024;
}

double seconds_of(const timeval& t) { return static_cast<double>(t.tv_sec) + 1e-6 * static_cast<double>(t.tv_usec); }

}  // namespace

ProcessMemory process_memory() {
  ProcessMemory m;
  std::ifstream in("/proc/self/status");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("VmRSS:", 0) == 0) m.rss_bytes = status_kib_line(line);
    if (line.rfind("VmHWM:", 0) == 0) m.peak_rss_bytes = status_kib_line(line);
  }
  return m;
}

double process_cpu_seconds() {
  rusage usage{};
  if (getrusage(RUSAGE_SELF, &usage) != 0) return 0.0;
  return seconds_of(usage.ru_utime) + seconds_of(usage.ru_stime);
}

CpuMeter::CpuMeter() : last_wall_(std::chrono::steady_clock::now()), last_cpu_(process_cpu_seconds()) {}

double CpuMeter::sample_percent() {
  const auto wall = std::chrono::steady_clock::now();
  const double cpu = process_cpu_seconds();
  const double seconds = std::chrono::duration<double>(wall - last_wall_).count();
  const double percent = seconds > 0.0 ? 100.0 * (cpu - last_cpu_) / seconds : 0.0;
  last_wall_ = wall;
  last_cpu_ = cpu;
  return percent;
}

CudaMemory cuda_memory(const torch::Device& device) {
  CudaMemory m;
#ifdef HRSSM_TORCH_CUDA
  if (!device.is_cuda()) return m;
  const auto index = device.has_index() ? device.index() : static_cast<c10::DeviceIndex>(0);
  // Index 0 of each stat array is the aggregate over pools (StatType::AGGREGATE in every version).
  const auto stats = c10::cuda::CUDACachingAllocator::getDeviceStats(index);
  m.available = true;
  m.allocated_bytes = stats.allocated_bytes[0].current;
  m.reserved_bytes = stats.reserved_bytes[0].current;
  m.peak_allocated_bytes = stats.allocated_bytes[0].peak;
#else
  (void)device;
#endif
  return m;
}

SectionTimers::SectionTimers() : interval_start_(Clock::now()) {}

NamedValues SectionTimers::take() {
  const auto now = Clock::now();
  const double interval = std::chrono::duration<double>(now - interval_start_).count();
  NamedValues out;
  double covered = 0.0;
  for (int s = 0; s < kSectionCount; ++s) {
    out.emplace_back(std::string("time/") + section_name(s) + "_seconds", seconds_[s]);
    covered += seconds_[s];
  }
  out.emplace_back("time/other_seconds", std::max(0.0, interval - covered));
  out.emplace_back("time/interval_seconds", interval);
  seconds_.fill(0.0);
  interval_start_ = now;
  return out;
}

NamedValues MachineStats::sample(int64_t replay_bytes) {
  const ProcessMemory memory = process_memory();
  NamedValues out = {{"machine/rss_mib", static_cast<double>(memory.rss_bytes) / kMiB},
                     {"machine/peak_rss_mib", static_cast<double>(memory.peak_rss_bytes) / kMiB},
                     {"machine/cpu_percent", cpu_.sample_percent()},
                     {"machine/replay_mib", static_cast<double>(replay_bytes) / kMiB}};
  const CudaMemory cuda = cuda_memory(device_);
  if (cuda.available) {
    out.emplace_back("machine/cuda_allocated_mib", static_cast<double>(cuda.allocated_bytes) / kMiB);
    out.emplace_back("machine/cuda_reserved_mib", static_cast<double>(cuda.reserved_bytes) / kMiB);
    out.emplace_back("machine/cuda_peak_allocated_mib", static_cast<double>(cuda.peak_allocated_bytes) / kMiB);
  }
  return out;
}

}  // namespace hrssm::train
