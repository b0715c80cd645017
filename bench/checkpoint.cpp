// Cost of one checkpoint's replay save against the replay's size.
//
// Fills a replay with N synthetic 64x64x3 steps (episodes of 500 steps, chunks of 1024, 6-dim
// actions), saves it once (the previous checkpoint), adds 5000 steps, then saves again while one
// thread keeps adding steps and another keeps sampling 16 x 64 batches. Prints the second save's
// time, the bytes it wrote against the new data plus the index, the process's peak RSS, the time
// the save spent in its locked part (waiting for the mutex included), and the longest single
// add() and sample() call during the save and during one second without a save before it.
//
// --mode incremental: both saves into one folder (what `hrssm train` does: only new steps are
// written). --mode full: each save into a fresh folder, so the whole replay is written (the cost
// of the earlier layout, which rewrote every chunk at every checkpoint).
//
// Usage: bench_checkpoint [--steps N=10000] [--add 5000] [--mode incremental|full] [--dir DIR]

#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include "replay/replay.h"
#include "train/machine_stats.h"

namespace fs = std::filesystem;
using hrssm::Rng;
using namespace hrssm::replay;
using Clock = std::chrono::steady_clock;

namespace {

constexpr int kSide = 64, kChannels = 3, kActions = 6, kEpisode = 500;

struct Args {
  int64_t steps = 10000;
  int64_t add = 5000;
  std::string mode = "incremental";
  std::string dir = (fs::temp_directory_path() / "hrssm_bench_checkpoint").string();
};

[[noreturn]] void usage(const char* why) {
  std::fprintf(stderr, "bench_checkpoint: %s\nusage: bench_checkpoint [--steps N] [--add K] "
               "[--mode incremental|full] [--dir DIR]\n", why);
  std::exit(2);
}

Args parse(int argc, char** argv) {
  Args a;
  for (int i = 1; i < argc; i += 2) {
    if (i + 1 >= argc) usage("an option without its value");
    const std::string key = argv[i], value = argv[i + 1];
    if (key == "--steps") a.steps = static_cast<int64_t>(std::atof(value.c_str()));
    else if (key == "--add") a.add = static_cast<int64_t>(std::atof(value.c_str()));
    else if (key == "--mode") a.mode = value;
    else if (key == "--dir") a.dir = value;
    else usage(("unknown option " + key).c_str());
  }
  if (a.steps < 2 * kEpisode || a.add < 1) usage("--steps must be >= 1000 and --add >= 1");
  if (a.mode != "incremental" && a.mode != "full") usage("--mode is incremental or full");
  return a;
}

// Appends steps to env 0; every image differs (its first bytes are the step's number).
class Filler {
 public:
  explicit Filler(Replay& r) : replay_(r), image_(kSide * kSide * kChannels), action_(kActions, 0.5f) {}
  void add(int64_t n) {
    for (int64_t i = 0; i < n; ++i, ++step_) {
      std::memcpy(image_.data(), &step_, sizeof step_);
      Transition t;
      t.image = image_.data();
      t.action = action_.data();
      t.reward = 1.f;
      t.is_first = step_ % kEpisode == 0;
      t.is_terminal = step_ % kEpisode == kEpisode - 1;
      replay_.add(0, t);
    }
  }

 private:
  Replay& replay_;
  std::vector<uint8_t> image_;
  std::vector<float> action_;
  int64_t step_ = 0;
};

double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

// Runs `call` repeatedly on its own thread until stopped; keeps the longest call.
class Repeater {
 public:
  template <class F>
  explicit Repeater(F call)
      : thread_([this, call]() mutable {
          while (!stop_) {
            const auto t0 = Clock::now();
            call();
            const double took = seconds_since(t0);
            double seen = longest_.load();
            while (took > seen && !longest_.compare_exchange_weak(seen, took)) {
            }
            ++calls_;
          }
        }) {}
  void stop() {
    stop_ = true;
    thread_.join();
  }
  // The longest call since the last take (a call in flight counts once it returns).
  double take_longest() { return longest_.exchange(0); }
  int64_t calls() const { return calls_; }

 private:
  std::atomic<bool> stop_{false};
  std::atomic<double> longest_{0};
  std::atomic<int64_t> calls_{0};
  std::thread thread_;
};

}  // namespace

int main(int argc, char** argv) {
  const Args args = parse(argc, argv);
  ReplayOptions o;
  o.height = o.width = kSide;
  o.channels = kChannels;
  o.action_dim = kActions;
  o.capacity = 2000000;
  o.chunk_steps = 1024;
  Replay replay(o, Rng(1));
  Filler filler(replay);
  filler.add(args.steps);
  fs::remove_all(args.dir);
  const bool full = args.mode == "full";
  const std::string first_dir = full ? args.dir + "/slot_0" : args.dir;
  const std::string second_dir = full ? args.dir + "/slot_1" : args.dir;
  auto t_first = Clock::now();
  const SaveResult previous = replay.save(first_dir, "index_0.json");
  const double first_save_s = seconds_since(t_first);
  filler.add(args.add);

  Repeater adder([&] {  // about the rate of a collecting run (1 step per ms)
    filler.add(1);
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  });
  Repeater sampler([&] { replay.sample(16, 64); });
  std::this_thread::sleep_for(std::chrono::milliseconds(200));  // both running before the save
  adder.take_longest();
  sampler.take_longest();
  // The same calls without a save, for comparison: on a loaded machine a call also waits for a core.
  std::this_thread::sleep_for(std::chrono::seconds(1));
  const double add_alone = adder.take_longest(), sample_alone = sampler.take_longest();
  const auto t0 = Clock::now();
  const SaveResult saved = replay.save(second_dir, "index_1.json");
  const double save_s = seconds_since(t0);
  const double add_during = adder.take_longest(), sample_during = sampler.take_longest();
  adder.stop();
  sampler.stop();
  Replay::remove_unnamed_files(second_dir, saved);
  if (full) fs::remove_all(first_dir);

  const int64_t step_bytes = kSide * kSide * kChannels + 4 * kActions + 4 + 2;
  const uint64_t index_bytes = fs::file_size(fs::path(second_dir) / saved.index);
  // The steps this save's snapshot holds beyond the previous one's (the adder ran meanwhile too).
  const uint64_t new_bytes = static_cast<uint64_t>((saved.steps - previous.steps) * step_bytes) + index_bytes;
  const double peak_rss_mb = static_cast<double>(hrssm::train::process_memory().peak_rss_bytes) / (1 << 20);
  std::printf("{\"mode\":\"%s\",\"steps\":%lld,\"added\":%lld,\"save_s\":%.3f,\"bytes_written\":%llu,"
              "\"new_data_and_index_bytes\":%llu,\"ratio\":%.3f,\"files_written\":%lld,\"locked_ms\":%.2f,"
              "\"longest_add_ms\":%.2f,\"longest_sample_ms\":%.2f,\"longest_add_ms_without_save\":%.2f,"
              "\"longest_sample_ms_without_save\":%.2f,\"adds\":%lld,\"samples\":%lld,"
              "\"peak_rss_mb\":%.0f,\"first_save_s\":%.3f}\n",
              args.mode.c_str(), static_cast<long long>(args.steps), static_cast<long long>(args.add), save_s,
              static_cast<unsigned long long>(saved.bytes_written), static_cast<unsigned long long>(new_bytes),
              static_cast<double>(saved.bytes_written) / static_cast<double>(new_bytes),
              static_cast<long long>(saved.files_written), 1e3 * saved.locked_seconds, 1e3 * add_during,
              1e3 * sample_during, 1e3 * add_alone, 1e3 * sample_alone, static_cast<long long>(adder.calls()), static_cast<long long>(sampler.calls()),
              peak_rss_mb, first_save_s);
  fs::remove_all(args.dir);
  return 0;
}
