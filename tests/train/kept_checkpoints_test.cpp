// Kept budgets (train/kept_checkpoints.h): the files' names,
// which budgets are due, and what a resume finds already kept or passed.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "common/error.h"
#include "train/kept_checkpoints.h"

namespace hrssm::train {
namespace {

namespace fs = std::filesystem;

TEST(KeptCheckpoints, NamesAndListing) {
  EXPECT_EQ(kept_checkpoint_name(100000), "frames-100000.pt");
  EXPECT_EQ(kept_checkpoint_path("runs/a", 250000), "runs/a/checkpoints/frames-250000.pt");
  const fs::path dir = fs::temp_directory_path() / ("hrssm_kept_list_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  EXPECT_TRUE(list_kept_checkpoints(dir.string()).empty());
  EXPECT_NE(describe_kept_checkpoints(dir.string()).find("keeps no checkpoints"), std::string::npos);
  fs::create_directories(dir / "checkpoints" / "frames-7.pt");  // a folder, not a file
  for (const char* name : {"frames-300.pt", "frames-150.pt", "frames-x.pt", "frames-20.pt.tmp", "other.pt"})
    std::ofstream(dir / "checkpoints" / name) << "x";
  EXPECT_EQ(list_kept_checkpoints(dir.string()), (std::vector<int64_t>{150, 300}));
  EXPECT_EQ(describe_kept_checkpoints(dir.string()),
            "the run keeps checkpoints/frames-150.pt, checkpoints/frames-300.pt");
  fs::remove_all(dir);
}

TEST(KeptCheckpoints, BudgetsAreDueOnceEachInOrder) {
  KeptBudgets budgets({5e5, 1e5, 2.5e5, 1e5});
  EXPECT_EQ(budgets.budgets(), (std::vector<int64_t>{100000, 250000, 500000}));
  EXPECT_TRUE(budgets.due(99998).empty());
  EXPECT_EQ(budgets.due(100000), (std::vector<int64_t>{100000}));
  budgets.kept(100000);
  EXPECT_TRUE(budgets.due(100002).empty());
  // A step that jumps over two budgets makes both due.
  EXPECT_EQ(budgets.due(600000), (std::vector<int64_t>{250000, 500000}));
  EXPECT_THROW(KeptBudgets({1.5}), UsageError);
  EXPECT_THROW(KeptBudgets({-100}), UsageError);
}

TEST(KeptCheckpoints, AResumeKeepsWhatWasKeptAndReportsAPassedBudgetOnce) {
  const fs::path dir = fs::temp_directory_path() / ("hrssm_kept_resume_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir / "checkpoints");
  // A killed run wrote frames-400.pt after its last checkpoint (300 frames).
  std::ofstream(dir / "checkpoints" / "frames-400.pt") << "x";
  KeptBudgets first({100, 200, 400, 500});
  first.kept(100);
  nlohmann::json meta;
  first.to_meta(meta);
  // Resumed at 300 frames with budgets 100..500: 200 was passed without a file.
  KeptBudgets resumed({100, 200, 400, 500});
  EXPECT_EQ(resumed.resume(meta, 300, dir.string()), (std::vector<int64_t>{200}));
  EXPECT_TRUE(resumed.due(450).empty());  // 400 is on disk: not rewritten
  EXPECT_EQ(resumed.due(500), (std::vector<int64_t>{500}));
  nlohmann::json after;
  resumed.to_meta(after);
  EXPECT_EQ(after["kept_checkpoints"], (std::vector<int64_t>{100, 400}));
  EXPECT_EQ(after["missed_checkpoints"], (std::vector<int64_t>{200}));
  // The next resume does not report 200 again.
  KeptBudgets again({100, 200, 400, 500});
  EXPECT_TRUE(again.resume(after, 350, dir.string()).empty());
  fs::remove_all(dir);
}

}  // namespace
}  // namespace hrssm::train
