// Incremental replay saves: a save into the same folder writes only the steps added since the
// last one (plus the index) and never rewrites a file an earlier index names; unnamed files go
// only when asked; a save killed at any moment leaves every index on disk loadable; a folder of
// the earlier format (one chunk_<id>.bin per chunk, version 1) loads and is adopted as it is.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <random>
#include <set>
#include <thread>

#include <nlohmann/json.hpp>

#include "common/crc32c.h"
#include "common/error.h"
#include "common/rng_json.h"
#include "replay/tiny_replay.h"

namespace hrssm::replay {
namespace {

namespace fs = std::filesystem;

constexpr int64_t kStepBytes = kH * kW * kC + 4 * kA + 4 + 1 + 1;  // one step in a chunk file

fs::path fresh_dir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / (name + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  return dir;
}

std::string read_bytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

std::map<std::string, std::string> folder_contents(const fs::path& dir) {
  std::map<std::string, std::string> out;
  for (const auto& e : fs::directory_iterator(dir)) out[e.path().filename().string()] = read_bytes(e.path());
  return out;
}

void expect_same_samples(Replay& a, Replay& b) {
  ASSERT_TRUE(a.rng().state() == b.rng().state());
  const Batch x = a.sample(8, 5), y = b.sample(8, 5);
  EXPECT_TRUE(torch::equal(x.image, y.image));
  EXPECT_TRUE(torch::equal(x.action, y.action));
  EXPECT_TRUE(torch::equal(x.reward, y.reward));
  EXPECT_TRUE(torch::equal(x.is_first, y.is_first));
}

TEST(ReplaySave, ASecondSaveWritesOnlyTheNewStepsAndKeepsTheEarlierFiles) {
  const fs::path dir = fresh_dir("hrssm_replay_incremental");
  Replay a(tiny_options(1000, 1, 3), Rng(3));
  add_episode(a, 0, 1, 7);  // chunks of 3: 3 + 3 + 1 steps (the last one still open)
  SaveResult first = a.save(dir.string(), "index_0.json");
  EXPECT_EQ(first.files_written, 3);
  EXPECT_EQ(first.steps, 7);
  EXPECT_EQ(first.bytes_written, 7 * kStepBytes + fs::file_size(dir / "index_0.json"));
  fs::copy_file(dir / "index_0.json", dir / "index_first.json");
  const std::map<std::string, std::string> before = folder_contents(dir);

  add_episode(a, 0, 2, 4);  // fills the open chunk (2 steps) and starts another (2 steps)
  const SaveResult second = a.save(dir.string(), "index_1.json");
  EXPECT_EQ(second.files_written, 2);
  EXPECT_EQ(second.bytes_written, 4 * kStepBytes + fs::file_size(dir / "index_1.json"));
  EXPECT_EQ(second.files.size(), 5u);
  const std::map<std::string, std::string> after = folder_contents(dir);
  for (const auto& [name, bytes] : before) EXPECT_EQ(after.at(name), bytes) << name << " was rewritten";

  const SaveResult third = a.save(dir.string(), "index_0.json");  // nothing new: the index alone
  EXPECT_EQ(third.files_written, 0);
  EXPECT_EQ(third.bytes_written, fs::file_size(dir / "index_0.json"));

  Replay b(tiny_options(1000, 1, 3), Rng(0));
  b.load(dir.string(), 11, "index_1.json");
  EXPECT_EQ(b.episode_lengths(), (std::vector<int64_t>{7, 4}));
  expect_same_samples(a, b);
  // The first index still names complete files: what a checkpoint written before the second
  // save would load.
  Replay c(tiny_options(1000, 1, 3), Rng(0));
  c.load(dir.string(), 7, "index_first.json");
  EXPECT_EQ(c.episode_lengths(), std::vector<int64_t>{7});
  for (const auto& row : rows_of(c.sample(4, 7)))
    for (const Step& s : row) EXPECT_EQ(s.tag, 1);
  // A resumed replay writes only what it adds after the load.
  add_episode(b, 0, 3, 2);
  EXPECT_EQ(b.save(dir.string(), "index_0.json").files_written, 1);
  fs::remove_all(dir);
}

TEST(ReplaySave, RemoveUnnamedFilesDeletesDroppedChunksAndOlderIndexes) {
  const fs::path dir = fresh_dir("hrssm_replay_unnamed");
  Replay a(tiny_options(6, 1, 3), Rng(3));
  add_episode(a, 0, 1, 6);  // chunks 0 and 1 (chunk_0.bin, chunk_1.bin)
  a.save(dir.string(), "index_0.json");
  add_episode(a, 0, 2, 3);  // over capacity: episode 1 goes, and with it chunks 0 and 1
  std::ofstream(dir / ".index_1.part-99.json") << "left by a killed save";
  const SaveResult saved = a.save(dir.string(), "index_1.json");
  EXPECT_EQ(saved.files, std::vector<std::string>{"chunk_2.bin"});
  Replay::remove_unnamed_files(dir.string(), saved);
  std::set<std::string> left;
  for (const auto& e : fs::directory_iterator(dir)) left.insert(e.path().filename().string());
  EXPECT_EQ(left, (std::set<std::string>{"chunk_2.bin", "index_1.json"}));
  Replay b(tiny_options(6, 1, 3), Rng(0));
  b.load(dir.string(), 3, "index_1.json");
  EXPECT_EQ(b.episode_lengths(), std::vector<int64_t>{3});
  fs::remove_all(dir);
}

// A child process adds and saves in a loop, alternating two indexes (never deleting files, as a
// run between its checkpoint and the cleanup); it is SIGKILLed at random moments. Whatever
// index files are on disk then must load: an index is written only after the files it names.
TEST(ReplaySave, AKilledSaveLeavesEveryIndexOnDiskLoadable) {
  ReplayOptions o = tiny_options(1 << 20, 1, 16);
  o.height = o.width = 32;  // 3 kB steps: saves take long enough for kills to land inside them
  std::mt19937 gen(5);
  int loaded = 0;
  for (int kill = 0; kill < 6; ++kill) {
    const fs::path dir = fresh_dir("hrssm_replay_kill");
    fs::create_directories(dir);
    const pid_t child = ::fork();
    ASSERT_GE(child, 0);
    if (child == 0) {
      ::alarm(20);  // never outlives the test
      Replay r(o, Rng(1));
      std::vector<uint8_t> image(32 * 32 * 3, 7);
      for (int i = 0;; ++i) {
        for (int s = 0; s < 40; ++s) {
          Transition t;
          t.image = image.data();
          t.is_first = s == 0;
          r.add(0, t);
        }
        r.save(dir.string(), "index_" + std::to_string(i % 2) + ".json");
      }
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20 + gen() % 200));
    ::kill(child, SIGKILL);
    int status = 0;
    ::waitpid(child, &status, 0);
    for (const char* index : {"index_0.json", "index_1.json"}) {
      if (!fs::exists(dir / index)) continue;
      Replay r(o, Rng(0));
      ASSERT_NO_THROW(r.load(dir.string(), -1, index)) << "kill " << kill << ": " << index;
      EXPECT_GT(r.size(), 0);
      EXPECT_EQ(r.size() % 40, 0);
      ++loaded;
    }
    fs::remove_all(dir);
  }
  EXPECT_GE(loaded, 4);  // most kills land after the first save
}

// The earlier format, written by hand: version 1, chunk_<id>.bin with the used steps of chunk
// <id>, field after field; one chunk with its size and CRC, one from before they were recorded.
void write_old_format(const fs::path& dir, int tag) {
  fs::create_directories(dir);
  nlohmann::json chunks = nlohmann::json::array();
  for (int id = 0; id < 2; ++id) {
    const int first = 3 * id, used = id == 0 ? 3 : 2;
    std::string bytes;
    for (int s = first; s < first + used; ++s) {
      std::string image(kH * kW * kC, '\0');
      image[0] = static_cast<char>(tag);
      image[1] = static_cast<char>(s);
      image[11] = static_cast<char>(200);
      bytes += image;
    }
    const auto put_floats = [&](std::initializer_list<float> values) {
      for (float v : values) bytes.append(reinterpret_cast<const char*>(&v), sizeof v);
    };
    for (int s = first; s < first + used; ++s)
      s == 0 ? put_floats({0.f, 0.f}) : put_floats({static_cast<float>(tag), static_cast<float>(s)});
    for (int s = first; s < first + used; ++s) put_floats({100.f * tag + s});
    for (int s = first; s < first + used; ++s) bytes += static_cast<char>(s == 0);
    bytes += std::string(used, '\0');  // is_terminal
    std::ofstream(dir / ("chunk_" + std::to_string(id) + ".bin"), std::ios::binary) << bytes;
    nlohmann::json c = {{"id", id}, {"used", used}, {"capacity", 3}};
    if (id == 0) {
      c["bytes"] = bytes.size();
      c["crc32c"] = crc32c(bytes.data(), bytes.size());
    }
    chunks.push_back(c);
  }
  const nlohmann::json index = {
      {"version", 1}, {"height", kH}, {"width", kW}, {"channels", kC}, {"action_dim", kA}, {"next_episode_id", 1},
      {"rng", rng_to_json(Rng(4))}, {"chunks", chunks},
      {"episodes", {{{"id", 0}, {"env", 0}, {"finished", true}, {"length", 5}, {"spans", {{0, 0, 3}, {1, 0, 2}}}}}}};
  std::ofstream(dir / "index.json") << index.dump();
}

TEST(ReplaySave, AFolderOfTheEarlierFormatLoadsAndIsAdoptedAsItIs) {
  const fs::path old_dir = fresh_dir("hrssm_replay_v1");
  write_old_format(old_dir, 9);
  Replay a(tiny_options(1000, 1, 3), Rng(0));
  a.load(old_dir.string(), 5);
  EXPECT_EQ(a.episode_lengths(), std::vector<int64_t>{5});
  EXPECT_TRUE(a.rng().state() == Rng(4).state());
  std::set<int> steps;
  for (const auto& row : rows_of(a.sample(16, 5))) {  // rows_of checks reward and action per step
    for (const Step& s : row) {
      EXPECT_EQ(s.tag, 9);
      steps.insert(s.step);
    }
  }
  EXPECT_EQ(steps, (std::set<int>{0, 1, 2, 3, 4}));
  // Saved into the same folder its files are kept (nothing rewritten); into another, all written.
  EXPECT_EQ(a.save(old_dir.string(), "index_0.json").files_written, 0);
  const fs::path new_dir = fresh_dir("hrssm_replay_v1_resaved");
  EXPECT_EQ(a.save(new_dir.string(), "index_1.json").files_written, 2);
  const Rng saved_rng = a.rng();
  for (const fs::path& dir : {old_dir, new_dir}) {
    a.rng() = saved_rng;
    Replay b(tiny_options(1000, 1, 3), Rng(0));
    b.load(dir.string(), 5, dir == old_dir ? "index_0.json" : "index_1.json");
    expect_same_samples(a, b);
  }
  // A damaged old chunk is still refused by name.
  std::ofstream(old_dir / "chunk_0.bin", std::ios::binary | std::ios::app) << "x";
  Replay c(tiny_options(1000, 1, 3), Rng(0));
  EXPECT_THROW(c.load(old_dir.string()), UsageError);
  EXPECT_EQ(c.size(), 0);
  fs::remove_all(old_dir);
  fs::remove_all(new_dir);
}

}  // namespace
}  // namespace hrssm::replay
