#include "sweep/scheduler.h"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstring>
#include <deque>
#include <fstream>
#include <map>
#include <thread>

#include "common/duration.h"
#include "common/file_lock.h"
#include "common/run_dir.h"

extern char** environ;

namespace hrssm::sweep {
namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

namespace {

std::atomic<bool> g_stop{false};
extern "C" void handle_sweep_stop(int) { g_stop.store(true); }

// Installs the stop handlers for the scheduler's lifetime and puts the old ones back.
class StopSignals {
 public:
  StopSignals() {
    g_stop.store(false);
    old_int_ = std::signal(SIGINT, handle_sweep_stop);
    old_term_ = std::signal(SIGTERM, handle_sweep_stop);
  }
  ~StopSignals() {
    std::signal(SIGINT, old_int_);
    std::signal(SIGTERM, old_term_);
  }

 private:
  void (*old_int_)(int);
  void (*old_term_)(int);
};

// Starts argv with stdin from /dev/null and stdout+stderr appended to `log`.
pid_t spawn_command(const std::vector<std::string>& command, const fs::path& log) {
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&actions, 1, log.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
  posix_spawn_file_actions_adddup2(&actions, 1, 2);
  std::vector<char*> argv;
  for (const auto& a : command) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, argv[0], &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) throw std::runtime_error("cannot start " + command[0] + ": " + std::strerror(rc));
  return pid;
}

std::string format_frames(int64_t frames) {
  char buf[32];
  if (frames >= 1000000) std::snprintf(buf, sizeof buf, "%.2fM", frames / 1e6);
  else if (frames >= 1000) std::snprintf(buf, sizeof buf, "%.1fk", frames / 1e3);
  else std::snprintf(buf, sizeof buf, "%lld", static_cast<long long>(frames));
  return buf;
}

struct Running {
  size_t index;
  Clock::time_point start;
  size_t next = 0;  // the index in Job::then of the command to start after this one
};

class Scheduler {
 public:
  Scheduler(const std::vector<Job>& jobs, const SchedulerOptions& o, const std::function<void(const JobResult&)>& cb)
      : jobs_(jobs), o_(o), on_change_(cb), results_(jobs.size()) {
    for (size_t i = 0; i < jobs.size(); ++i) {
      results_[i].name = jobs[i].name;
      results_[i].frames = last_logged_frames(jobs[i].dir);
      start_frames_ += std::min(results_[i].frames, jobs[i].target_frames);
      total_frames_ += jobs[i].target_frames;
      pending_.push_back(i);
    }
  }

  std::vector<JobResult> run() {
    StopSignals signals;
    const auto start = Clock::now();
    auto last_progress = Clock::now() - std::chrono::hours(1);
    bool changed = true;
    while (!pending_.empty() || !running_.empty()) {
      if (g_stop.load()) stop_all();
      while (!g_stop.load() && static_cast<int>(running_.size()) < o_.jobs && !pending_.empty()) {
        start_next();
        changed = true;
      }
      changed |= reap();
      const auto now = Clock::now();
      if (changed || now - last_progress >= std::chrono::duration<double>(o_.progress_seconds)) {
        print_progress(std::chrono::duration<double>(now - start).count());
        last_progress = now;
        changed = false;
      }
      if (!running_.empty()) std::this_thread::sleep_for(std::chrono::duration<double>(o_.poll_seconds));
    }
    return results_;
  }

 private:
  void start_next() {
    const size_t i = pending_.front();
    pending_.pop_front();
    const Job& job = jobs_[i];
    fs::create_directories(job.dir);
    if (file_is_locked((job.dir / kRunLockFile).string())) {
      results_[i].status = RunStatus::kBusy;
      std::fprintf(o_.out, "sweep: %s is being trained by another process; skipped\n", job.name.c_str());
      on_change_(results_[i]);
      return;
    }
    running_[spawn_command(job.argv, job.dir / o_.log_name)] = {i, Clock::now()};
    results_[i].status = RunStatus::kRunning;
    on_change_(results_[i]);
  }

  // Collects every job that has exited; true when one did.
  bool reap() {
    bool any = false;
    for (;;) {
      int status = 0;
      const pid_t pid = ::waitpid(-1, &status, WNOHANG);
      if (pid <= 0) break;
      auto it = running_.find(pid);
      if (it == running_.end()) continue;  // not ours
      Running r = it->second;
      running_.erase(it);
      const Job& job = jobs_[r.index];
      if (WIFEXITED(status) && WEXITSTATUS(status) == 0 && !g_stop.load() && r.next < job.then.size()) {
        const auto& command = job.then[r.next++];
        running_[spawn_command(command, job.dir / o_.log_name)] = r;
        continue;
      }
      finish(r, status);
      any = true;
    }
    return any;
  }

  void finish(const Running& r, int wait_status) {
    JobResult& res = results_[r.index];
    const Job& job = jobs_[r.index];
    res.seconds += std::chrono::duration<double>(Clock::now() - r.start).count();
    res.frames = last_logged_frames(job.dir);
    res.exit_code = WIFEXITED(wait_status) ? WEXITSTATUS(wait_status) : 128 + WTERMSIG(wait_status);
    if (res.exit_code == 0) res.status = RunStatus::kDone;
    else if (g_stop.load()) res.status = RunStatus::kStopped;
    else res.status = RunStatus::kFailed;
    if (res.status == RunStatus::kFailed)
      std::fprintf(o_.out, "sweep: run %s failed (exit code %d); the end of %s:\n%s\n", job.name.c_str(), res.exit_code,
                   (job.dir / o_.log_name).c_str(), file_tail(job.dir / o_.log_name, o_.tail_lines).c_str());
    on_change_(res);
  }

  // Passes the stop on once, then waits for the jobs to exit (train checkpoints first).
  void stop_all() {
    if (stopping_) return;
    stopping_ = true;
    std::fprintf(o_.out, "sweep: stopping %zu running job(s); rerun the same command to resume\n", running_.size());
    for (const auto& [pid, r] : running_) ::kill(pid, SIGTERM);
    pending_.clear();
  }

  void print_progress(double elapsed) {
    // The running jobs' frames, read here (every progress_seconds) rather than at every poll.
    for (auto& [pid, r] : running_) results_[r.index].frames = last_logged_frames(jobs_[r.index].dir);
    // Counted from the statuses, so that after a stop the jobs never started still show as
    // pending (and stopped or busy ones as none of the four).
    int done = 0, failed = 0, running = 0, pending = 0;
    int64_t frames = 0;
    for (size_t i = 0; i < jobs_.size(); ++i) {
      done += results_[i].status == RunStatus::kDone;
      failed += results_[i].status == RunStatus::kFailed;
      running += results_[i].status == RunStatus::kRunning;
      pending += results_[i].status == RunStatus::kPending;
      frames += std::min(results_[i].frames, jobs_[i].target_frames);
    }
    // The rate of this sweep process only: frames a run had before it started do not count.
    const double rate = elapsed > 0 ? static_cast<double>(frames - start_frames_) / elapsed : 0.0;
    const double eta = rate > 0 ? static_cast<double>(total_frames_ - frames) / rate : -1.0;
    std::fprintf(o_.out, "%s\n",
                 progress_line(done, running, failed, pending, static_cast<int>(jobs_.size()), frames, total_frames_, eta)
                     .c_str());
    std::fflush(o_.out);
  }

  const std::vector<Job>& jobs_;
  const SchedulerOptions& o_;
  const std::function<void(const JobResult&)>& on_change_;
  std::vector<JobResult> results_;
  std::deque<size_t> pending_;
  std::map<pid_t, Running> running_;
  int64_t start_frames_ = 0, total_frames_ = 0;
  bool stopping_ = false;
};

}  // namespace

std::string progress_line(int done, int running, int failed, int pending, int runs, int64_t frames,
                          int64_t total_frames, double eta_seconds) {
  char buf[256];
  std::snprintf(buf, sizeof buf, "sweep: %d/%d done, %d running, %d failed, %d pending | %s/%s frames | ETA %s", done,
                runs, running, failed, pending, format_frames(frames).c_str(), format_frames(total_frames).c_str(),
                running + pending == 0 ? "0s" : format_duration(eta_seconds).c_str());
  return buf;
}

std::string file_tail(const fs::path& path, int lines) {
  std::ifstream in(path);
  if (!in) return "";
  std::deque<std::string> last;
  for (std::string line; std::getline(in, line);) {
    last.push_back(line);
    if (static_cast<int>(last.size()) > lines) last.pop_front();
  }
  std::string out;
  for (const auto& l : last) out += "  | " + l + "\n";
  if (!out.empty()) out.pop_back();
  return out;
}

std::vector<JobResult> run_jobs(const std::vector<Job>& jobs, const SchedulerOptions& options,
                                const std::function<void(const JobResult&)>& on_change) {
  if (options.jobs < 1) throw std::invalid_argument("run_jobs: jobs must be >= 1");
  return Scheduler(jobs, options, on_change).run();
}

}  // namespace hrssm::sweep
