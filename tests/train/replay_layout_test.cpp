// The replay beside a run's checkpoint: a run writes one folder (replay_store) that later
// checkpoints only add to, and a logdir of the earlier layout (the whole replay in
// replay_<slot>/, version-1 index, a checkpoint without "replay_layout") resumes and moves over.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <iterator>

#include <nlohmann/json.hpp>

#include "support/driver_run.h"
#include "support/scratch_files.h"
#include "train/checkpoint.h"

namespace hrssm::train {
namespace {

namespace fs = std::filesystem;

using test_support::read_all;

CheckpointParts parts_of(agent::Agent& agent) { return {agent.checkpoint_modules(), agent.checkpoint_optimizers()}; }

// Rewrites the store's index `index` as a version-1 folder: chunk_<id>.bin holding each chunk's
// steps field after field (the store's files hold runs of steps, each field after field).
void write_old_folder(const fs::path& store, const std::string& index, const fs::path& out, int64_t step_image_bytes,
                      int64_t action_dim) {
  nlohmann::json j = nlohmann::json::parse(read_all(store / index));
  const int64_t field_bytes[5] = {step_image_bytes, 4 * action_dim, 4, 1, 1};
  fs::create_directories(out);
  for (nlohmann::json& c : j["chunks"]) {
    std::vector<std::string> fields(5);
    for (const nlohmann::json& f : c["files"]) {
      const std::string bytes = read_all(store / f["name"].get<std::string>());
      const int64_t n = f["count"].get<int64_t>();
      int64_t at = 0;
      for (int k = 0; k < 5; ++k) {
        fields[k] += bytes.substr(static_cast<size_t>(at), static_cast<size_t>(n * field_bytes[k]));
        at += n * field_bytes[k];
      }
    }
    std::ofstream(out / ("chunk_" + std::to_string(c["id"].get<int64_t>()) + ".bin"), std::ios::binary)
        << fields[0] + fields[1] + fields[2] + fields[3] + fields[4];
    c.erase("files");  // version 1 from before sizes and checksums were recorded
  }
  j["version"] = 1;
  std::ofstream(out / "index.json") << j.dump();
}

TEST(ReplayLayout, ALogdirOfTheEarlierTwoSlotLayoutResumesAndMovesToTheStore) {
  const fs::path logdir = fs::temp_directory_path() / ("hrssm_replay_layout_" + std::to_string(::getpid()));
  fs::remove_all(logdir);
  int64_t replay_steps = 0;
  {
    DriverRun run(200, logdir);
    ASSERT_EQ(run.driver->run(), 0);
    replay_steps = run.driver->replay().size();
  }
  ASSERT_TRUE(fs::exists(logdir / "replay_store"));
  EXPECT_FALSE(fs::exists(logdir / "replay_0") || fs::exists(logdir / "replay_1"));
  {
    // Make it a logdir of the earlier layout: its checkpoint names slot s of replay_<s>/.
    DriverRun run(200, logdir);
    nlohmann::json meta = load_checkpoint((logdir / "checkpoint.pt").string(), parts_of(*run.agent));
    ASSERT_EQ(meta.at("replay_layout"), "store");
    const int slot = meta.at("replay_slot").get<int>();
    write_old_folder(logdir / "replay_store", "index_" + std::to_string(slot) + ".json",
                     logdir / ("replay_" + std::to_string(slot)), 16 * 16 * 3, run.train_envs->action_dim());
    fs::remove_all(logdir / "replay_store");
    meta.erase("replay_layout");
    save_checkpoint((logdir / "checkpoint.pt").string(), parts_of(*run.agent), meta);
  }
  {
    DriverRun run(200, logdir);
    ASSERT_TRUE(run.driver->load_checkpoint());
    EXPECT_EQ(run.driver->replay().size(), replay_steps);
    EXPECT_EQ(run.driver->counters().policy_steps, 100);
  }
  {
    DriverRun run(300, logdir);  // resumes, trains on, checkpoints into the store
    ASSERT_EQ(run.driver->run(), 0);
    EXPECT_TRUE(run.driver->resumed());
    EXPECT_EQ(run.driver->counters().policy_steps, 150);
  }
  EXPECT_FALSE(fs::exists(logdir / "replay_0") || fs::exists(logdir / "replay_1"));
  DriverRun run(300, logdir);
  ASSERT_TRUE(run.driver->load_checkpoint());
  EXPECT_GT(run.driver->replay().size(), replay_steps);
  fs::remove_all(logdir);
}

}  // namespace
}  // namespace hrssm::train
