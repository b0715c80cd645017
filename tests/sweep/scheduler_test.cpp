#include "sweep/scheduler.h"

#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include "common/file_lock.h"
#include "common/error.h"
#include "common/run_dir.h"
#include "sweep/manifest.h"

namespace hrssm::sweep {
namespace {

namespace fs = std::filesystem;

class SchedulerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = fs::temp_directory_path() / ("hrssm_sched_" + std::to_string(::getpid()) + "_" +
                                         ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(root_);
    fs::create_directories(root_);
    out_ = std::tmpfile();
  }
  void TearDown() override {
    std::fclose(out_);
    fs::remove_all(root_);
  }
  // A job running `script` in /bin/sh, in its own directory.
  Job shell_job(const std::string& name, const std::string& script, int64_t frames = 100) {
    return Job{name, root_ / name, {"/bin/sh", "-c", script}, frames, {}};
  }
  std::string console() {
    std::fflush(out_);
    std::rewind(out_);
    std::string text;
    char buf[4096];
    for (size_t n; (n = std::fread(buf, 1, sizeof buf, out_)) > 0;) text.append(buf, n);
    return text;
  }
  SchedulerOptions options(int jobs) {
    SchedulerOptions o;
    o.jobs = jobs;
    o.poll_seconds = 0.02;
    o.out = out_;
    return o;
  }
  fs::path root_;
  std::FILE* out_ = nullptr;
};

TEST_F(SchedulerTest, ReportsDoneAndFailedJobsWithTheFailuresLogTail) {
  const std::string ok = "echo '{\"step\": 40}' > metrics.jsonl; echo '{\"step\": 100}' >> metrics.jsonl";
  std::vector<Job> jobs = {shell_job("good", "cd " + (root_ / "good").string() + " && " + ok),
                           shell_job("bad", "echo first line; echo 'boom: the model diverged'; exit 3")};
  std::vector<std::string> events;
  const auto results = run_jobs(jobs, options(1), [&](const JobResult& r) {
    events.push_back(r.name + ":" + status_name(r.status));
  });
  ASSERT_EQ(results.size(), 2u);
  EXPECT_EQ(results[0].status, RunStatus::kDone);
  EXPECT_EQ(results[0].exit_code, 0);
  EXPECT_EQ(results[0].frames, 100);
  EXPECT_EQ(results[1].status, RunStatus::kFailed);
  EXPECT_EQ(results[1].exit_code, 3);
  EXPECT_EQ(events, (std::vector<std::string>{"good:running", "good:done", "bad:running", "bad:failed"}));
  const std::string text = console();
  EXPECT_NE(text.find("run bad failed (exit code 3)"), std::string::npos) << text;
  EXPECT_NE(text.find("  | boom: the model diverged"), std::string::npos) << text;
  EXPECT_NE(text.find("sweep: 1/2 done, 0 running, 1 failed, 0 pending"), std::string::npos) << text;
  // The job's output went to its log, not to the console.
  EXPECT_EQ(text.find("\nfirst line"), std::string::npos);
  EXPECT_NE(text.find("  | first line"), std::string::npos);
  EXPECT_NE(file_tail(root_ / "bad" / "train.log", 5).find("first line"), std::string::npos);
}

TEST_F(SchedulerTest, RunsAtMostJobsAtATime) {
  const fs::path trace = root_ / "trace";
  std::vector<Job> jobs;
  for (int i = 0; i < 5; ++i)
    jobs.push_back(shell_job("j" + std::to_string(i),
                             "echo s >> " + trace.string() + "; sleep 0.3; echo e >> " + trace.string()));
  run_jobs(jobs, options(2), [](const JobResult&) {});
  std::ifstream in(trace);
  int now = 0, most = 0, starts = 0;
  for (std::string line; std::getline(in, line);) {
    now += line == "s" ? 1 : -1;
    starts += line == "s";
    most = std::max(most, now);
  }
  EXPECT_EQ(starts, 5);
  EXPECT_EQ(most, 2);
}

TEST_F(SchedulerTest, SkipsAJobWhoseDirectoryIsLockedByATrainer) {
  fs::create_directories(root_ / "taken");
  const auto lock = FileLock::try_acquire((root_ / "taken" / kRunLockFile).string());
  ASSERT_TRUE(lock);
  std::vector<Job> jobs = {shell_job("taken", "touch " + (root_ / "ran").string())};
  const auto results = run_jobs(jobs, options(1), [](const JobResult&) {});
  EXPECT_EQ(results[0].status, RunStatus::kBusy);
  EXPECT_FALSE(fs::exists(root_ / "ran"));
  EXPECT_NE(console().find("taken is being trained by another process"), std::string::npos);
}

TEST_F(SchedulerTest, AStopSignalStopsRunningJobsAndStartsNoOthers) {
  std::vector<Job> jobs = {shell_job("long", "sleep 30"), shell_job("next", "touch " + (root_ / "ran").string())};
  std::thread stopper([] {
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    ::kill(::getpid(), SIGTERM);  // the scheduler's handler catches it
  });
  const auto start = std::chrono::steady_clock::now();
  const auto results = run_jobs(jobs, options(1), [](const JobResult&) {});
  stopper.join();
  EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(10));
  EXPECT_EQ(results[0].status, RunStatus::kStopped);
  EXPECT_EQ(results[1].status, RunStatus::kPending);
  EXPECT_FALSE(fs::exists(root_ / "ran"));
  EXPECT_NE(console().find("sweep: 0/2 done, 0 running, 0 failed, 1 pending"), std::string::npos) << console();
}

TEST(ProgressLine, CountsFramesAndEta) {
  EXPECT_EQ(progress_line(3, 2, 1, 2, 8, 52100, 160000, 3900),
            "sweep: 3/8 done, 2 running, 1 failed, 2 pending | 52.1k/160.0k frames | ETA 1h05m00s");
  EXPECT_EQ(progress_line(2, 0, 0, 0, 2, 200, 200, -1), "sweep: 2/2 done, 0 running, 0 failed, 0 pending | 200/200 frames | ETA 0s");
  EXPECT_EQ(progress_line(1, 0, 0, 5, 8, 900, 8000, 10), "sweep: 1/8 done, 0 running, 0 failed, 5 pending | 900/8.0k frames | ETA 10s");
}

TEST(Manifest, RoundTripsAndReadsTheLastLoggedFrames) {
  const fs::path dir = fs::temp_directory_path() / ("hrssm_manifest_" + std::to_string(::getpid()));
  fs::create_directories(dir / "runs" / "a");
  SweepSpec spec;
  spec.agents = {"hrssm"};
  spec.tasks = {"cartpole_balance"};
  spec.vary = {parse_vary("rssm.deter=64")};
  Manifest m;
  m.runs.push_back({plan_runs(spec)[0], "runs/a", 400, RunStatus::kFailed, 1, 300, 12.5});
  write_manifest(dir, m);
  const Manifest back = read_manifest(dir);
  ASSERT_EQ(back.runs.size(), 1u);
  EXPECT_EQ(back.runs[0].run.name, m.runs[0].run.name);
  EXPECT_EQ(back.runs[0].run.varied, m.runs[0].run.varied);
  EXPECT_EQ(back.runs[0].run.train_args, m.runs[0].run.train_args);
  EXPECT_EQ(back.runs[0].status, RunStatus::kFailed);
  EXPECT_EQ(back.runs[0].frames, 300);
  EXPECT_DOUBLE_EQ(back.runs[0].seconds, 12.5);

  EXPECT_EQ(last_logged_frames(dir / "runs" / "a"), 0);
  std::ofstream(dir / "runs" / "a" / kRunMetricsFile) << "{\"step\": 200, \"x\": 1}\n{\"step\": 400}\n{\"step\": 6";
  EXPECT_EQ(last_logged_frames(dir / "runs" / "a"), 400);  // a half-written last row is ignored

  std::ofstream(dir / kManifestFile) << "[1, 2]";
  EXPECT_THROW(read_manifest(dir), std::exception);
  fs::remove_all(dir);
}

// fuzz/regressions/{sweep_manifest,metrics}: a number that is no int64 ("seed": 1e300) was cast
// by nlohmann's get<int64_t>() unchecked (undefined behaviour under UBSan); found by review,
// confirmed with the fuzz harnesses. The manifest is refused by name, the metrics row skipped.
TEST(Manifest, FuzzFoundNumbersThatAreNoInt64AreRefusedOrSkipped) {
  const fs::path dir = fs::temp_directory_path() / ("hrssm_manifest_num_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const auto manifest_with = [&](const std::string& field) {
    std::ofstream(dir / kManifestFile, std::ios::trunc)
        << R"({"version": 1, "runs": [{"name": "a", "agent": "d", "task": "t", "distraction": "n", "varied": {},)"
        << R"( "args": [], "logdir": "x", "status": "done", )" << field << "}]}";
  };
  for (const std::string bad : {R"("seed": 1e300, "steps": 1)", R"("seed": 1, "steps": 2.5)",
                                R"("seed": 1, "steps": 1, "exit_code": 99999999999)",
                                R"("seed": 1, "steps": 1, "frames": "7")"}) {
    manifest_with(bad);
    try {
      read_manifest(dir);
      ADD_FAILURE() << "accepted " << bad;
    } catch (const UsageError& e) {
      EXPECT_NE(std::string(e.what()).find("is not a sweep manifest"), std::string::npos) << e.what();
    }
  }
  manifest_with(R"("seed": 1, "steps": 1000.0, "frames": 5)");
  EXPECT_EQ(read_manifest(dir).runs.at(0).steps, 1000);

  std::ofstream(dir / kRunMetricsFile, std::ios::trunc) << "{\"step\": 300}\n{\"step\": 1e300}\n";
  EXPECT_EQ(last_logged_frames(dir), 300);
  fs::remove_all(dir);
}

TEST_F(SchedulerTest, FollowUpCommandsRunInOrderIntoTheSameLogAndStopAtTheFirstFailure) {
  Job good = shell_job("good", "echo train");
  good.then = {{"/bin/sh", "-c", "echo eval1"}, {"/bin/sh", "-c", "echo eval2"}};
  Job bad = shell_job("bad", "echo train");
  bad.then = {{"/bin/sh", "-c", "echo evalA; exit 4"}, {"/bin/sh", "-c", "echo never"}};
  Job broken = shell_job("broken", "exit 5");
  broken.then = {{"/bin/sh", "-c", "echo never"}};
  const auto results = run_jobs({good, bad, broken}, options(2), [](const JobResult&) {});
  ASSERT_EQ(results.size(), 3u);
  EXPECT_EQ(results[0].status, RunStatus::kDone);
  EXPECT_EQ(results[1].status, RunStatus::kFailed);
  EXPECT_EQ(results[1].exit_code, 4);
  EXPECT_EQ(results[2].status, RunStatus::kFailed);
  EXPECT_EQ(results[2].exit_code, 5);
  const auto log = [&](const std::string& name) {
    std::ifstream in(root_ / name / "train.log");
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
  };
  EXPECT_EQ(log("good"), "train\neval1\neval2\n");
  EXPECT_EQ(log("bad"), "train\nevalA\n");
  EXPECT_EQ(log("broken"), "");
}

}  // namespace
}  // namespace hrssm::sweep
