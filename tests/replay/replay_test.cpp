#include "replay/replay.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <map>
#include <set>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "common/error.h"
#include "common/fields.h"
#include "replay/tiny_replay.h"

namespace hrssm::replay {
namespace {

TEST(ReplayOptions, DefaultsAreTheEmbeddedOnes) {
  const ReplayOptions o;
  EXPECT_EQ(o.capacity, config_defaults().get<int64_t>("replay.size"));
  EXPECT_EQ(o.capacity, 1000000);  // docs/spec.md §1.1: 1e6 transitions
  EXPECT_EQ(o.chunk_steps, 1024);
  EXPECT_EQ(o.seed, -1);
  EXPECT_FALSE(o.on_disk);
}

TEST(ReplayOptions, TheFieldTableNamesEveryKeyOfTheBlockOnce) {
  std::set<std::string> keys;
  for (const auto& pair : fields::values(ReplayOptions()))
    EXPECT_TRUE(keys.insert(pair.first).second) << pair.first << " twice";
  const std::vector<std::string> block = config_defaults().block_keys("replay");
  EXPECT_EQ(keys, std::set<std::string>(block.begin(), block.end()));
}

TEST(ReplayOptions, OverridesReachTheirFieldsAndWriteBack) {
  const Config c = Config::load({}, {"replay.size=5e3", "replay.chunk=16", "replay.seed=0", "replay.on_disk=true"});
  const ReplayOptions o = fields::read<ReplayOptions>(c);
  EXPECT_EQ(o.capacity, 5000);
  EXPECT_EQ(o.chunk_steps, 16);
  EXPECT_EQ(o.seed, 0);
  EXPECT_TRUE(o.on_disk);
  Config back = Config::load({});
  fields::write(o, back);
  EXPECT_EQ(fields::values(fields::read<ReplayOptions>(back)), fields::values(o));
}

TEST(Replay, ShapesAndDtypes) {
  Replay r(tiny_options(), Rng(1));
  add_episode(r, 0, 1, 5);
  const Batch b = r.sample(3, 7);
  EXPECT_EQ(b.image.sizes(), (std::vector<int64_t>{3, 7, kH, kW, kC}));
  EXPECT_EQ(b.image.dtype(), torch::kUInt8);
  EXPECT_EQ(b.action.sizes(), (std::vector<int64_t>{3, 7, kA}));
  EXPECT_EQ(b.action.dtype(), torch::kFloat32);
  EXPECT_EQ(b.reward.sizes(), (std::vector<int64_t>{3, 7}));
  EXPECT_EQ(b.is_first.dtype(), torch::kBool);
  EXPECT_EQ(b.is_terminal.dtype(), torch::kBool);
}

TEST(Replay, RowsContinueFromTheStartOfNextEpisodesWithIsFirstAtJunctions) {
  // Two envs writing interleaved streams; chunk size 3 makes episodes span several chunks.
  Replay r(tiny_options(1000, 2, 3), Rng(7));
  const std::map<int, int> lengths = {{1, 5}, {2, 4}, {3, 7}, {4, 2}};
  for (int s = 0; s < 7; ++s) {
    if (s < 5) add_step(r, 0, 1, s);
    if (s < 7) add_step(r, 1, 3, s);
  }
  add_step(r, 0, 2, 0);  // a new episode ends env 0's first one
  for (int s = 1; s < 4; ++s) add_step(r, 0, 2, s);
  add_step(r, 1, 4, 0);
  add_step(r, 1, 4, 1, true);
  int junctions = 0;
  for (const auto& row : rows_of(r.sample(200, 12))) {
    ASSERT_TRUE(row[0].first);
    const int len0 = lengths.at(row[0].tag);
    EXPECT_LE(row[0].step, len0 - 2);  // start in [0, len-2]
    for (size_t t = 1; t < row.size(); ++t) {
      const Step& prev = row[t - 1];
      const Step& cur = row[t];
      const bool continues = cur.tag == prev.tag && cur.step == prev.step + 1;
      if (!continues) {
        // A segment ends only at its episode's end, and the next starts at step 0.
        EXPECT_EQ(prev.step, lengths.at(prev.tag) - 1);
        EXPECT_EQ(cur.step, 0);
        EXPECT_TRUE(cur.first);
        ++junctions;
      } else {
        EXPECT_EQ(cur.first, cur.step == 0);  // no is_first inside a segment
      }
    }
  }
  EXPECT_GT(junctions, 100);  // rows of 12 exceed every episode (max 7): junctions are common
}

TEST(Replay, IsFirstForcedAtRowStartMidEpisode) {
  Replay r(tiny_options(), Rng(3));
  add_episode(r, 0, 1, 40);
  int mid_starts = 0;
  for (const auto& row : rows_of(r.sample(50, 4))) {
    EXPECT_TRUE(row[0].first);
    mid_starts += row[0].step > 0;
    // Later is_first only where the row wraps into the start of an (here: the same) episode.
    for (size_t t = 1; t < row.size(); ++t) EXPECT_EQ(row[t].first, row[t].step == 0);
  }
  EXPECT_GT(mid_starts, 40);
}

TEST(Replay, EpisodeChoiceIsProportionalToLength) {
  Replay r(tiny_options(), Rng(11));
  add_episode(r, 0, 1, 2);
  add_episode(r, 0, 2, 6);
  add_episode(r, 0, 3, 12);
  add_episode(r, 0, 4, 1);  // one step: never sampled
  const int n = 20000;
  std::map<int, int> count;
  std::map<int, std::map<int, int>> starts;
  for (const auto& row : rows_of(r.sample(n, 1))) {
    ++count[row[0].tag];
    ++starts[row[0].tag][row[0].step];
  }
  EXPECT_EQ(count[4], 0);
  const std::map<int, double> p = {{1, 2.0 / 20}, {2, 6.0 / 20}, {3, 12.0 / 20}};
  for (const auto& [tag, prob] : p) {
    const double sd = std::sqrt(n * prob * (1 - prob));
    EXPECT_NEAR(count[tag], n * prob, 4 * sd) << "episode " << tag;
  }
  // Start index uniform over [0, len-2]: episode 3 has 11 possible starts, never 11.
  EXPECT_EQ(starts[3].count(11), 0u);
  EXPECT_EQ(starts[3].size(), 11u);
  EXPECT_EQ(starts[1].size(), 1u);  // length 2 -> always start 0
}

TEST(Replay, UnfinishedEpisodesAreSampleable) {
  Replay r(tiny_options(), Rng(5));
  EXPECT_THROW(r.sample(1, 1), std::runtime_error);
  add_step(r, 0, 9, 0);
  EXPECT_THROW(r.sample(1, 1), std::runtime_error);  // one step is not enough
  add_step(r, 0, 9, 1);
  add_step(r, 0, 9, 2);
  for (const auto& row : rows_of(r.sample(10, 2))) EXPECT_EQ(row[0].tag, 9);
}

TEST(Replay, StreamMustStartWithIsFirst) {
  Replay r(tiny_options(100, 2), Rng(5));
  EXPECT_THROW(add_step(r, 1, 1, 3), std::logic_error);
  add_step(r, 0, 1, 0);
  add_step(r, 0, 1, 1, true);  // terminal ends the episode
  EXPECT_THROW(add_step(r, 0, 1, 2), std::logic_error);
  EXPECT_THROW(add_step(r, 2, 1, 0), std::out_of_range);
}

TEST(Replay, CapacityDropsOldestFinishedEpisodes) {
  Replay r(tiny_options(10, 1, 4), Rng(2));
  for (int e = 0; e < 4; ++e) add_episode(r, 0, e, 4);
  EXPECT_EQ(r.episode_lengths(), (std::vector<int64_t>{4, 4}));
  EXPECT_EQ(r.size(), 8);
  for (const auto& row : rows_of(r.sample(100, 1))) EXPECT_GE(row[0].tag, 2);
  // Released chunks: 8 live steps in chunks of 4 need at most 3 chunks (one partly dropped).
  const int64_t chunk_bytes = Chunk(StepLayout{kH * kW * kC, kA}, 4, "").bytes();
  EXPECT_LE(r.memory_bytes(), 3 * chunk_bytes);
  for (int e = 4; e < 40; ++e) add_episode(r, 0, e, 4);
  EXPECT_EQ(r.size(), 8);
  EXPECT_LE(r.memory_bytes(), 3 * chunk_bytes);  // memory does not grow with the stream
}

TEST(Replay, UnfinishedEpisodeIsNeverCut) {
  Replay r(tiny_options(3, 1, 4), Rng(2));
  for (int s = 0; s < 6; ++s) add_step(r, 0, 1, s);
  EXPECT_EQ(r.size(), 6);
  add_step(r, 0, 2, 0);  // the first episode is now finished and goes
  EXPECT_EQ(r.episode_lengths(), (std::vector<int64_t>{1}));
}

TEST(Replay, MemoryIsCloseToRawBytes) {
  ReplayOptions o = tiny_options(100000, 1, 256);
  o.height = o.width = 64;
  Replay r(o, Rng(0));
  std::vector<uint8_t> image(64 * 64 * 3, 1);
  Transition t;
  t.image = image.data();
  for (int s = 0; s < 1024; ++s) {
    t.is_first = s == 0;
    r.add(0, t);
  }
  const double raw = 1024.0 * (64 * 64 * 3 + kA * 4 + 4 + 2);
  EXPECT_LE(r.memory_bytes(), raw * 1.01);
  EXPECT_GE(r.memory_bytes(), raw);
}

TEST(Replay, SaveLoadRoundTrip) {
  const auto dir = (std::filesystem::temp_directory_path() / "hrssm_replay_save").string();
  std::filesystem::remove_all(dir);
  Replay a(tiny_options(1000, 2, 3), Rng(21));
  add_episode(a, 0, 1, 5);
  add_episode(a, 1, 2, 8);
  for (int s = 0; s < 4; ++s) add_step(a, 0, 3, s);  // unfinished
  a.sample(4, 6);  // advance the RNG
  a.save(dir);
  Replay b(tiny_options(1000, 2, 3), Rng(999));
  b.load(dir);
  EXPECT_EQ(b.episode_lengths(), a.episode_lengths());
  EXPECT_EQ(b.size(), a.size());
  EXPECT_TRUE(b.rng().state() == a.rng().state());
  const Batch x = a.sample(16, 10), y = b.sample(16, 10);
  EXPECT_TRUE(torch::equal(x.image, y.image));
  EXPECT_TRUE(torch::equal(x.action, y.action));
  EXPECT_TRUE(torch::equal(x.reward, y.reward));
  EXPECT_TRUE(torch::equal(x.is_first, y.is_first));
  EXPECT_TRUE(torch::equal(x.is_terminal, y.is_terminal));
  // After a resume each env starts a fresh episode.
  EXPECT_THROW(add_step(b, 0, 3, 4), std::logic_error);
  add_episode(b, 0, 5, 3);
  EXPECT_EQ(b.episode_lengths().back(), 3);

  ReplayOptions other = tiny_options(1000, 2, 3);
  other.action_dim = 3;
  Replay c(other, Rng(0));
  EXPECT_THROW(c.load(dir), UsageError);
  EXPECT_THROW(c.load(dir + "/missing"), UsageError);
}

// The message of a refused load, after checking that the replay was left empty.
std::string load_error(Replay& r, const std::string& dir) {
  try {
    r.load(dir);
  } catch (const UsageError& e) {
    EXPECT_EQ(r.size(), 0);
    return e.what();
  }
  return "";
}

// A fresh temporary folder holding a saved replay of one 7-step episode (chunks of 3).
std::filesystem::path saved_seven_steps(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / name;
  std::filesystem::remove_all(dir);
  Replay a(tiny_options(1000, 1, 3), Rng(5));
  add_episode(a, 0, 1, 7);
  a.save(dir.string());
  return dir;
}

TEST(Replay, CorruptTruncatedOrDamagedFilesAreRefusedByNameAndLeaveItEmpty) {
  namespace fs = std::filesystem;
  const fs::path dir = saved_seven_steps("hrssm_replay_corrupt");
  const fs::path chunk = dir / "chunk_0.bin";
  std::string bytes;
  {
    std::ifstream in(chunk, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), {});
  }
  const auto write_chunk = [&](const std::string& content) {
    std::ofstream(chunk, std::ios::binary | std::ios::trunc) << content;
  };
  std::string flipped = bytes;
  flipped[5] = static_cast<char>(flipped[5] ^ 1);
  write_chunk(flipped);
  Replay b(tiny_options(1000, 1, 3), Rng(0));
  EXPECT_NE(load_error(b, dir.string()).find("'" + chunk.string() + "' is corrupt"), std::string::npos);
  write_chunk(bytes.substr(0, bytes.size() - 1));
  EXPECT_NE(load_error(b, dir.string()).find("'" + chunk.string() + "' is missing or short"), std::string::npos);
  write_chunk(bytes + "x");
  EXPECT_NE(load_error(b, dir.string()).find("has another size than its index says"), std::string::npos);
  write_chunk(bytes);
  std::ofstream(dir / "index.json", std::ios::trunc) << R"({"version": 1, "height": 2})";
  EXPECT_NE(load_error(b, dir.string()).find("index.json' is damaged"), std::string::npos);
}

// Indexes that Replay::load used to trust (found by review while writing fuzz/fuzz_replay_index;
// the checks are in replay/replay_index.cpp): a huge chunk id (resize to 10^12 slots), used >
// capacity (a heap overflow while reading the chunk), a span naming a chunk that is not listed (a
// null dereference), an episode longer than its spans (reads past them when sampling) and a float
// RNG word (an unchecked cast; fuzz/regressions/replay_index). Each is refused by name, empty.
TEST(Replay, IndexThatWouldOverrunOrExhaustMemoryIsRefusedAsInconsistent) {
  namespace fs = std::filesystem;
  const fs::path dir = saved_seven_steps("hrssm_replay_inconsistent");
  nlohmann::json good;
  std::ifstream(dir / "index.json") >> good;
  const auto refused = [&](const std::function<void(nlohmann::json&)>& damage, const std::string& message) {
    nlohmann::json index = good;
    damage(index);
    std::ofstream(dir / "index.json", std::ios::trunc) << index.dump();
    Replay b(tiny_options(1000, 1, 3), Rng(0));
    const std::string error = load_error(b, dir.string());
    EXPECT_NE(error.find("index.json' is inconsistent"), std::string::npos) << error;
    EXPECT_NE(error.find(message), std::string::npos) << error;
  };
  refused([](nlohmann::json& j) { j["chunks"][0]["id"] = 1000000000000; }, "id 1000000000000");
  refused([](nlohmann::json& j) { j["chunks"][0]["used"] = 4; }, "used 4 is not an integer in [0, 3]");
  refused([](nlohmann::json& j) { j["chunks"][0]["capacity"] = int64_t{1} << 40; }, "capacity");
  refused([](nlohmann::json& j) { j["episodes"][0]["spans"][0][0] = 9; }, "names chunk 9, which is not listed");
  refused([](nlohmann::json& j) { j["episodes"][0]["spans"][0][2] = 4; }, "count 4");
  refused([](nlohmann::json& j) { j["episodes"][0]["length"] = 8; }, "has length 8 but spans of 7 steps");
  refused([](nlohmann::json& j) { j["rng"]["s"][1] = 1.2e34; }, "RNG state");
  std::ofstream(dir / "index.json", std::ios::trunc) << good.dump();
  Replay c(tiny_options(1000, 1, 3), Rng(0));
  c.load(dir.string());
  EXPECT_EQ(c.episode_lengths(), std::vector<int64_t>{7});
}

TEST(Replay, SpillModeKeepsChunksInFiles) {
  const auto spill = std::filesystem::temp_directory_path() / "hrssm_replay_spill";
  std::filesystem::remove_all(spill);
  {
    ReplayOptions o = tiny_options(1000, 1, 4);
    o.spill_dir = spill.string();
    Replay r(o, Rng(4));
    add_episode(r, 0, 1, 10);  // 3 chunks
    EXPECT_EQ(std::distance(std::filesystem::directory_iterator(spill), {}), 3);
    for (const auto& row : rows_of(r.sample(20, 6))) EXPECT_TRUE(row[0].first);
  }
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(spill), {}), 0);
}

TEST(Replay, SamplingIsReproducibleAndSeeded) {
  const auto fill = [](Replay& r) {
    add_episode(r, 0, 1, 9);
    add_episode(r, 0, 2, 13);
  };
  Replay a(tiny_options(), replay_rng(5, -1)), b(tiny_options(), replay_rng(5, -1)),
      c(tiny_options(), replay_rng(6, -1));
  fill(a), fill(b), fill(c);
  const auto xa = a.sample(8, 5), xb = b.sample(8, 5), xc = c.sample(8, 5);
  EXPECT_TRUE(torch::equal(xa.image, xb.image));
  EXPECT_FALSE(torch::equal(xa.image, xc.image));
  // A fixed replay_seed ignores the run seed (the reference's RandomState(0)).
  EXPECT_TRUE(replay_rng(5, 0).state() == Rng(0).state());
  EXPECT_TRUE(replay_rng(6, 0).state() == replay_rng(5, 0).state());
  EXPECT_TRUE(replay_rng(5, -1).state() == Rng(5).fork("replay").state());
}

}  // namespace
}  // namespace hrssm::replay

namespace hrssm::replay {
namespace {

// Paper-sized batch (16 x 64 of 64x64x3): checks contents and prints the sampling time.
TEST(ReplayTiming, PaperSizedBatch) {
  ReplayOptions o;
  o.action_dim = 6;
  o.num_envs = 4;
  o.capacity = 100000;
  Replay r(o, Rng(1));
  std::vector<uint8_t> image(64 * 64 * 3);
  const float action[6] = {0.5f, 0, 0, 0, 0, 0};
  for (int s = 0; s < 501; ++s) {
    for (int env = 0; env < 4; ++env) {
      std::fill(image.begin(), image.end(), static_cast<uint8_t>((s + 64 * env) % 251));
      Transition t;
      t.image = image.data();
      t.action = action;
      t.reward = static_cast<float>(s);
      t.is_first = s == 0;
      r.add(env, t);
    }
  }
  r.sample(16, 64);  // warm-up
  const int reps = 20;
  const auto t0 = std::chrono::steady_clock::now();
  Batch b;
  for (int i = 0; i < reps; ++i) b = r.sample(16, 64);
  const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count() / reps;
  std::printf("replay.sample(16, 64) at 64x64x3: %.2f ms per batch (%lld MB stored)\n", ms,
              static_cast<long long>(r.memory_bytes() >> 20));
  // Every pixel of a step equals (reward + 64 * env) % 251 for some env in 0..3.
  const auto img = b.image.reshape({16 * 64, -1});
  const auto rew = b.reward.reshape({16 * 64});
  for (int64_t i = 0; i < 16 * 64; i += 97) {
    const int v = img[i][0].item<int>();
    const int s = static_cast<int>(rew[i].item<float>());
    bool ok = false;
    for (int env = 0; env < 4; ++env) ok |= v == (s + 64 * env) % 251;
    EXPECT_TRUE(ok);
    EXPECT_TRUE(torch::equal(img[i], torch::full_like(img[i], v)));
  }
  EXPECT_TRUE(torch::all(b.action.select(2, 0) == 0.5f).item<bool>());
  // Junction rows start where reward (= step index) is 0, besides each row's first position.
  EXPECT_TRUE(torch::all(b.is_first.slice(1, 1) == (b.reward.slice(1, 1) == 0)).item<bool>());
}

}  // namespace
}  // namespace hrssm::replay

namespace hrssm::replay {
namespace {

TEST(ReplayPool, HeldBatchesAreNeverOverwritten) {
  Replay r(tiny_options(), Rng(8));
  add_episode(r, 0, 1, 30);
  add_episode(r, 0, 2, 30);
  Batch held = r.sample(4, 5);
  const torch::Tensor view = held.image.select(0, 0);  // a view keeps the memory referenced too
  const torch::Tensor snapshot = held.image.clone();
  const torch::Tensor view_snapshot = view.clone();
  std::vector<const void*> seen;
  for (int i = 0; i < 10; ++i) {
    Batch b = r.sample(4, 5);
    EXPECT_NE(b.image.data_ptr(), held.image.data_ptr());
    seen.push_back(b.image.data_ptr());
  }
  EXPECT_TRUE(torch::equal(held.image, snapshot));
  EXPECT_TRUE(torch::equal(view, view_snapshot));
  // Dropped batches are recycled: far fewer distinct buffers than samples.
  std::sort(seen.begin(), seen.end());
  EXPECT_LE(std::unique(seen.begin(), seen.end()) - seen.begin(), 2);
}

}  // namespace
}  // namespace hrssm::replay
