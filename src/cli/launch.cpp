#include "cli/launch.h"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <fstream>
#include <string>
#include <vector>

#include "common/error.h"
#include "dist/port.h"
#include "train/driver.h"

namespace hrssm::cli {
namespace {

int parse_int(const std::string& text, const std::string& what, int lo, int hi) {
  try {
    size_t used = 0;
    const long v = std::stol(text, &used);
    if (used == text.size() && v >= lo && v <= hi) return static_cast<int>(v);
  } catch (const std::exception&) {
  }
  throw UsageError(what + " must be an integer in " + std::to_string(lo) + ".." + std::to_string(hi) + ", got '" +
                   text + "'");
}

const char* env(const char* name) {
  const char* v = std::getenv(name);
  return v && *v ? v : nullptr;
}

// This process's arguments, as the kernel has them.
std::vector<std::string> own_arguments() {
  std::ifstream in("/proc/self/cmdline", std::ios::binary);
  std::vector<std::string> args;
  std::string arg;
  while (std::getline(in, arg, '\0')) args.push_back(arg);
  return args;
}

std::atomic<int> g_forward_signal{0};
extern "C" void remember_signal(int sig) { g_forward_signal.store(sig); }

struct Child {
  int rank = 0;
  pid_t pid = -1;
  int err_fd = -1;     // read end of its stderr
  std::string partial;  // an unfinished line
  std::deque<std::string> tail;  // its last lines
  bool running = true;
  int status = 0;
};

constexpr size_t kTailLines = 30;

void emit_line(Child& c, const std::string& line) {
  if (c.rank == 0)
    std::fprintf(stderr, "%s\n", line.c_str());
  else
    std::fprintf(stderr, "[rank %d] %s\n", c.rank, line.c_str());
  c.tail.push_back(line);
  if (c.tail.size() > kTailLines) c.tail.pop_front();
}

// Reads what the child wrote; false at end of file.
bool drain(Child& c) {
  char buf[4096];
  const ssize_t n = ::read(c.err_fd, buf, sizeof buf);
  if (n <= 0) {
    if (n < 0 && (errno == EINTR || errno == EAGAIN)) return true;
    if (!c.partial.empty()) emit_line(c, c.partial);
    c.partial.clear();
    ::close(c.err_fd);
    c.err_fd = -1;
    return false;
  }
  c.partial.append(buf, static_cast<size_t>(n));
  size_t start = 0;
  for (size_t nl; (nl = c.partial.find('\n', start)) != std::string::npos; start = nl + 1)
    emit_line(c, c.partial.substr(start, nl - start));
  c.partial.erase(0, start);
  return true;
}

int exit_code_of(int status) {
  if (WIFEXITED(status)) return WEXITSTATUS(status);
  if (WIFSIGNALED(status)) return 128 + WTERMSIG(status);
  return 1;
}

std::string describe(int status) {
  if (WIFSIGNALED(status)) return std::string("was killed by signal ") + std::to_string(WTERMSIG(status)) + " (" +
                                  strsignal(WTERMSIG(status)) + ")";
  return "exited with code " + std::to_string(exit_code_of(status));
}

}  // namespace

RankPlace rank_place(int rank_flag, int world_size_flag, const std::string& master_flag) {
  RankPlace p;
  if (const char* v = env("RANK")) p.rank = parse_int(v, "RANK", 0, 1 << 20);
  if (const char* v = env("WORLD_SIZE")) p.world_size = parse_int(v, "WORLD_SIZE", 1, 1 << 20);
  if (const char* v = env("LOCAL_RANK")) p.local_rank = parse_int(v, "LOCAL_RANK", 0, 1 << 20);
  if (const char* v = env("MASTER_ADDR")) p.master_addr = v;
  if (const char* v = env("MASTER_PORT")) p.master_port = parse_int(v, "MASTER_PORT", 1, 65535);
  if (rank_flag >= 0) p.rank = rank_flag;
  if (world_size_flag >= 0) p.world_size = world_size_flag;
  if (!master_flag.empty()) {
    const size_t colon = master_flag.rfind(':');
    if (colon == std::string::npos || colon == 0)
      throw UsageError("--master must be HOST:PORT, got '" + master_flag + "'");
    p.master_addr = master_flag.substr(0, colon);
    p.master_port = parse_int(master_flag.substr(colon + 1), "--master's port", 1, 65535);
  }
  if (p.rank >= 0 && p.world_size < 0)
    throw UsageError("a rank (RANK or --rank) needs the world size too (WORLD_SIZE or --world-size)");
  if (p.rank >= 0 && p.rank >= p.world_size)
    throw UsageError("rank " + std::to_string(p.rank) + " is outside world size " + std::to_string(p.world_size));
  return p;
}

int launch_local(int nproc, double grace_seconds) {
  const std::vector<std::string> args = own_arguments();
  if (args.empty()) throw std::runtime_error("cannot read /proc/self/cmdline");
  const int port = dist::free_loopback_port();
  std::vector<Child> children(static_cast<size_t>(nproc));
  std::fflush(nullptr);
  for (int r = 0; r < nproc; ++r) {
    int fds[2];
    if (::pipe2(fds, O_CLOEXEC) != 0) throw std::runtime_error(std::string("pipe: ") + std::strerror(errno));
    const pid_t pid = ::fork();
    if (pid < 0) throw std::runtime_error(std::string("fork: ") + std::strerror(errno));
    if (pid == 0) {
      // The child: a rank dies with the launcher, writes its stderr into the pipe.
      ::prctl(PR_SET_PDEATHSIG, SIGTERM);
      ::dup2(fds[1], STDERR_FILENO);
      ::setenv("RANK", std::to_string(r).c_str(), 1);
      ::setenv("LOCAL_RANK", std::to_string(r).c_str(), 1);
      ::setenv("WORLD_SIZE", std::to_string(nproc).c_str(), 1);
      ::setenv("MASTER_ADDR", "127.0.0.1", 1);
      ::setenv("MASTER_PORT", std::to_string(port).c_str(), 1);
      std::vector<char*> argv;
      for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
      argv.push_back(nullptr);
      ::execv("/proc/self/exe", argv.data());
      std::fprintf(stderr, "hrssm train: cannot start rank %d: %s\n", r, std::strerror(errno));
      ::_exit(127);
    }
    ::close(fds[1]);
    children[r].rank = r;
    children[r].pid = pid;
    children[r].err_fd = fds[0];
  }

  // The terminal's Ctrl-C reaches the ranks itself (same process group); a SIGTERM sent to the
  // launcher alone is passed on.
  struct sigaction sa{};
  sa.sa_handler = remember_signal;
  ::sigaction(SIGINT, &sa, nullptr);
  ::sigaction(SIGTERM, &sa, nullptr);

  int failed = -1;  // the first rank that failed
  auto kill_deadline = std::chrono::steady_clock::time_point::max();
  bool killed = false;
  auto signal_all = [&](int sig) {
    for (auto& c : children)
      if (c.running) ::kill(c.pid, sig);
  };
  for (;;) {
    if (const int sig = g_forward_signal.exchange(0); sig == SIGTERM) signal_all(SIGTERM);
    std::vector<pollfd> fds;
    std::vector<Child*> owners;
    for (auto& c : children)
      if (c.err_fd >= 0) {
        fds.push_back({c.err_fd, POLLIN, 0});
        owners.push_back(&c);
      }
    if (!fds.empty()) {
      if (::poll(fds.data(), fds.size(), 100) > 0)
        for (size_t i = 0; i < fds.size(); ++i)
          if (fds[i].revents & (POLLIN | POLLHUP | POLLERR)) drain(*owners[i]);
    } else {
      ::usleep(50 * 1000);
    }
    bool any_running = false;
    int failed_now = -1;  // the first rank found failed in this round
    for (auto& c : children) {
      if (!c.running) continue;
      int status = 0;
      if (::waitpid(c.pid, &status, WNOHANG) == c.pid) {
        c.running = false;
        c.status = status;
        const int code = exit_code_of(status);
        // 130: stopped on request (SIGINT/SIGTERM); kDivergedExitCode: training diverged. Every
        // rank ends so together, having saved its part of the checkpoint.
        const bool failure = code != 0 && code != 130 && code != train::kDivergedExitCode;
        // Several ranks found gone in one round: one killed by a signal is the cause, the others
        // exited on its closed connection.
        if (failure && (failed_now < 0 || (WIFSIGNALED(status) && !WIFSIGNALED(children[failed_now].status))))
          failed_now = c.rank;
      }
      any_running = any_running || c.running;
    }
    if (failed_now >= 0 && failed < 0) {
      failed = failed_now;
      signal_all(SIGTERM);
      kill_deadline =
          std::chrono::steady_clock::now() + std::chrono::milliseconds(static_cast<int64_t>(grace_seconds * 1000));
    }
    if (!any_running) break;
    if (!killed && std::chrono::steady_clock::now() > kill_deadline) {
      signal_all(SIGKILL);
      killed = true;
    }
  }
  for (auto& c : children)
    while (c.err_fd >= 0 && drain(c)) {
    }
  if (failed >= 0) {
    const Child& c = children[failed];
    std::string tail;
    for (const auto& line : c.tail) tail += "  " + line + "\n";
    if (tail.empty()) tail = "  (none: it wrote nothing to stderr)\n";
    std::fprintf(stderr, "hrssm train: rank %d of %d %s; the other ranks were stopped. Its last lines:\n%s", c.rank,
                 nproc, describe(c.status).c_str(), tail.c_str());
    return exit_code_of(c.status);
  }
  int code = 0;
  for (const auto& c : children) code = std::max(code, exit_code_of(c.status));
  return code;
}

}  // namespace hrssm::cli
