// run.keep_checkpoints end to end: a debug run keeps exactly checkpoints/frames-<F>.pt at its
// budgets; eval, probe and export read them with --at / --checkpoint and get those weights (the
// counters the run printed when it kept each, the same episodes as checkpoint.pt where the run
// ended at a budget); a missing or damaged one exits 2 naming it and listing the kept ones; a
// resume does not rewrite what was kept and says once that it passed a budget it never kept.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <set>

#include <nlohmann/json.hpp>

#include "support/program.h"


namespace hrssm {
namespace {

namespace fs = std::filesystem;
using test_support::ProgramResult;
using test_support::read_all;

class KeptCheckpointsTest : public test_support::ProgramTest {
 protected:
  static std::string train(const std::string& steps, const std::string& keep) {
    return "train --preset debug --task cartpole_balance --threads 1 --device cpu --logdir run --steps " + steps +
           " --set 'run.keep_checkpoints=" + keep + "'";
  }
  // The stdout JSON of a command that must succeed.
  nlohmann::json json_of(const std::string& args) const {
    const ProgramResult r = hrssm(args);
    EXPECT_EQ(r.code, 0) << args << "\n" << r.err;
    return r.code == 0 ? nlohmann::json::parse(r.out) : nlohmann::json::object();
  }
  std::set<std::string> kept_files() const {
    std::set<std::string> names;
    for (const auto& e : fs::directory_iterator(dir_ / "run" / "checkpoints")) names.insert(e.path().filename().string());
    return names;
  }
};

// The gradient steps the run printed when it kept `file`; -1 when it did not print it.
int64_t kept_gradient_steps(const std::string& err, const std::string& file, int64_t frames) {
  std::smatch m;
  const std::regex line("kept [^\\n]*" + file + " \\(" + std::to_string(frames) + " frames, ([0-9]+) gradient steps\\)");
  return std::regex_search(err, m, line) ? std::stoll(m[1].str()) : -1;
}

size_t count_of(const std::string& text, const std::string& what) {
  size_t n = 0;
  for (size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

TEST_F(KeptCheckpointsTest, BudgetsAreKeptReadAndNeverRewritten) {
  // debug: 2 frames per policy step, training from 100 frames on; budgets at 150 and the end, 300.
  ProgramResult r = hrssm(train("300", "[150, 300]"));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(kept_files(), (std::set<std::string>{"frames-150.pt", "frames-300.pt"}));
  const int64_t steps_150 = kept_gradient_steps(r.err, "frames-150.pt", 150);
  const int64_t steps_300 = kept_gradient_steps(r.err, "frames-300.pt", 300);
  ASSERT_GT(steps_150, 0) << r.err;
  ASSERT_GT(steps_300, steps_150) << r.err;

  const std::string eval = "eval --logdir run --episodes 1 --threads 1 --device cpu";
  const nlohmann::json latest = json_of(eval);
  const nlohmann::json at_300 = json_of(eval + " --at 300");
  const nlohmann::json at_150 = json_of(eval + " --at 1.5e2");
  EXPECT_EQ(at_300["frames"], 300);
  EXPECT_EQ(at_300["gradient_steps"], steps_300);
  EXPECT_EQ(at_300["checkpoint"], "checkpoints/frames-300.pt");
  EXPECT_FALSE(latest.contains("checkpoint"));
  // The run ended at its last budget: the kept weights are checkpoint.pt's, episode for episode.
  EXPECT_EQ(at_300["gradient_steps"], latest["gradient_steps"]);
  EXPECT_EQ(at_300["returns"], latest["returns"]);
  EXPECT_EQ(at_150["frames"], 150);
  EXPECT_EQ(at_150["gradient_steps"], steps_150);
  const nlohmann::json named = json_of(eval + " --checkpoint frames-150.pt");
  const nlohmann::json by_path = json_of(eval + " --checkpoint run/checkpoints/frames-150.pt");
  EXPECT_EQ(named["returns"], at_150["returns"]);
  EXPECT_EQ(by_path["gradient_steps"], steps_150);
  EXPECT_EQ(json_of("probe --logdir run --threads 1 --device cpu --at 150")["gradient_steps"], steps_150);
  EXPECT_EQ(json_of("export --logdir run --at 150 --out p.hrssm")["gradient_steps"], steps_150);
  EXPECT_EQ(json_of("export --check p.hrssm")["frames"], 150);

  // Missing, ambiguous, malformed, damaged: exit 2, naming the file and the kept ones.
  const std::string listed = "the run keeps checkpoints/frames-150.pt, checkpoints/frames-300.pt";
  r = hrssm(eval + " --at 200");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("run/checkpoints/frames-200.pt' does not exist"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find(listed), std::string::npos) << r.err;
  r = hrssm("probe --logdir run --checkpoint nothing.pt");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("'nothing.pt' does not exist"), std::string::npos) << r.err;
  EXPECT_EQ(hrssm(eval + " --at 150 --checkpoint frames-150.pt").code, 2);
  EXPECT_EQ(hrssm(eval + " --at 1.5").code, 2);
  const fs::path kept_150 = dir_ / "run" / "checkpoints" / "frames-150.pt";
  std::string bytes = read_all(kept_150);
  bytes[bytes.size() / 2] = static_cast<char>(bytes[bytes.size() / 2] ^ 0x40);
  std::ofstream(kept_150, std::ios::binary | std::ios::trunc) << bytes;
  for (const std::string& command : {eval + " --at 150", std::string("export --logdir run --at 150 --out q.hrssm")}) {
    r = hrssm(command);
    EXPECT_EQ(r.code, 2) << command;
    EXPECT_NE(r.err.find("frames-150.pt' is corrupt"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(listed), std::string::npos) << r.err;
  }
  EXPECT_FALSE(fs::exists(dir_ / "q.hrssm"));

  // A resume leaves the kept files alone (the damaged one too: it is the user's to remove).
  r = hrssm(train("400", "[150, 300]"));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(read_all(kept_150), bytes);
  EXPECT_EQ(kept_files(), (std::set<std::string>{"frames-150.pt", "frames-300.pt"}));
  // Budgets added on resume: 200 was passed (said once, never written), 450 is kept.
  const std::string warning = "run.keep_checkpoints has 200 frames, which this run passed";
  r = hrssm(train("500", "[150, 200, 300, 450]") + " --override-config");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(count_of(r.err, warning), 1u) << r.err;
  EXPECT_EQ(kept_files(), (std::set<std::string>{"frames-150.pt", "frames-300.pt", "frames-450.pt"}));
  EXPECT_EQ(kept_gradient_steps(r.err, "frames-450.pt", 450), json_of(eval + " --at 450")["gradient_steps"]);
  r = hrssm(train("520", "[150, 200, 300, 450]"));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(count_of(r.err, warning), 0u) << r.err;
}

}  // namespace
}  // namespace hrssm
