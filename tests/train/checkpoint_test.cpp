#include "train/checkpoint.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "common/error.h"
#include "support/scratch_files.h"

namespace hrssm::train {
namespace {

namespace fs = std::filesystem;

using test_support::fresh_dir;
using test_support::read_all;

struct Exploding : torch::nn::Module {
  void save(torch::serialize::OutputArchive&) const override { throw std::runtime_error("boom"); }
};

TEST(Checkpoint, FailedModuleSaveLeavesOldCheckpoint) {
  const fs::path dir = fresh_dir("hrssm_ckpt_module_fail");
  const std::string path = (dir / "latest.pt").string();
  torch::nn::Linear lin(3, 2);
  save_checkpoint(path, {{{"lin", lin.get()}}, {}}, {{"step", 1}});
  const std::string before = read_all(path);
  Exploding bad;
  EXPECT_THROW(save_checkpoint(path, {{{"lin", lin.get()}, {"bad", &bad}}, {}}, {{"step", 2}}), std::runtime_error);
  EXPECT_EQ(read_all(path), before);
  EXPECT_EQ(load_checkpoint(path, {{{"lin", lin.get()}}, {}})["step"], 1);
}

TEST(Checkpoint, ModulesOptimizersAndMetaRoundTrip) {
  const fs::path dir = fresh_dir("hrssm_ckpt_roundtrip");
  const std::string path = (dir / "latest.pt").string();
  torch::manual_seed(0);
  torch::nn::Linear a(4, 3);
  torch::optim::Adam opt(a->parameters(), torch::optim::AdamOptions(1e-2));
  for (int i = 0; i < 3; ++i) {
    opt.zero_grad();
    a(torch::ones({2, 4})).pow(2).sum().backward();
    opt.step();
  }
  Rng rng(42);
  rng.normal();  // leaves a cached spare
  rng.next_u64();
  const nlohmann::json meta = {{"step", 12345}, {"rng", rng_to_json(rng)}};
  save_checkpoint(path, {{{"wm", a.get()}}, {{"wm_opt", &opt}}}, meta);

  torch::nn::Linear b(4, 3);
  torch::optim::Adam opt_b(b->parameters(), torch::optim::AdamOptions(1e-2));
  const nlohmann::json back = load_checkpoint(path, {{{"wm", b.get()}}, {{"wm_opt", &opt_b}}});
  EXPECT_EQ(back["step"], 12345);
  EXPECT_TRUE(torch::equal(a->weight, b->weight));
  EXPECT_TRUE(torch::equal(a->bias, b->bias));
  Rng restored(0);
  rng_from_json(back["rng"], restored);
  EXPECT_TRUE(restored.state() == rng.state());
  EXPECT_EQ(restored.normal(), rng.normal());  // the cached spare survived bit for bit
  EXPECT_EQ(restored.next_u64(), rng.next_u64());

  // Same optimizer state: one more identical step gives identical parameters.
  for (auto* o : {&opt, &opt_b}) o->zero_grad();
  a(torch::ones({2, 4})).pow(2).sum().backward();
  b(torch::ones({2, 4})).pow(2).sum().backward();
  opt.step();
  opt_b.step();
  EXPECT_TRUE(torch::allclose(a->weight, b->weight, 0, 0));

  torch::nn::Linear wrong(5, 3);
  EXPECT_THROW(load_checkpoint(path, {{{"wm", wrong.get()}}, {}}), UsageError);
  EXPECT_THROW(load_checkpoint(path, {{{"missing", b.get()}}, {}}), UsageError);
  EXPECT_THROW(load_checkpoint((dir / "none.pt").string(), {}), UsageError);
}

TEST(Checkpoint, RngStateRoundTripWithoutFiles) {
  Rng a(7);
  for (int i = 0; i < 5; ++i) a.uniform();
  Rng b(1);
  b.set_state(a.state());
  for (int i = 0; i < 10; ++i) EXPECT_EQ(a.next_u64(), b.next_u64());
  EXPECT_EQ(b.seed(), 7u);
  EXPECT_EQ(a.fork("x").next_u64(), b.fork("x").next_u64());
}

// What a refused load says, or "" when it loaded.
std::string load_error(const std::string& path, torch::nn::Module& module) {
  try {
    load_checkpoint(path, {{{"lin", &module}}, {}});
    return "";
  } catch (const UsageError& e) {
    return e.what();
  }
}

TEST(Checkpoint, TruncatedOrBitFlippedFilesAreRefusedByName) {
  const fs::path dir = fresh_dir("hrssm_ckpt_corrupt");
  const std::string path = (dir / "checkpoint.pt").string();
  torch::nn::Linear lin(3, 2);
  save_checkpoint(path, {{{"lin", lin.get()}}, {}}, {{"step", 7}});
  const std::string good = read_all(path);
  EXPECT_EQ(good.substr(0, 7), "HRSSMCK");
  EXPECT_EQ(load_error(path, *lin), "");

  std::ofstream(path, std::ios::binary | std::ios::trunc) << good.substr(0, good.size() - 100);
  std::string why = load_error(path, *lin);
  EXPECT_NE(why.find("'" + path + "' is truncated or damaged"), std::string::npos) << why;

  // One bit anywhere in the payload: in the middle of the tensor data and in the zip directory.
  for (size_t at : {good.size() / 2, good.size() - 10}) {
    std::string flipped = good;
    flipped[at] = static_cast<char>(flipped[at] ^ 0x10);
    std::ofstream(path, std::ios::binary | std::ios::trunc) << flipped;
    why = load_error(path, *lin);
    EXPECT_NE(why.find("'" + path + "' is corrupt: its checksum does not match"), std::string::npos) << why;
  }

  std::string newer = good;
  newer[8] = 9;  // format 9
  std::ofstream(path, std::ios::binary | std::ios::trunc) << newer;
  EXPECT_NE(load_error(path, *lin).find("has format 9; this program reads up to 2"), std::string::npos);

  std::ofstream(path, std::ios::binary | std::ios::trunc) << "not a checkpoint at all, just text";
  EXPECT_NE(load_error(path, *lin).find("is not an hrssm checkpoint"), std::string::npos);
}

TEST(Checkpoint, ABareTorchArchiveOfTheFirstFormatStillLoads) {
  const fs::path dir = fresh_dir("hrssm_ckpt_legacy");
  const std::string path = (dir / "checkpoint.pt").string();
  torch::manual_seed(3);
  torch::nn::Linear lin(3, 2);
  torch::serialize::OutputArchive archive, sub;
  lin->save(sub);
  archive.write("module/lin", sub);
  archive.write("meta", c10::IValue(std::string(R"({"step": 11})")));
  archive.save_to(path);
  torch::nn::Linear back(3, 2);
  EXPECT_EQ(load_checkpoint(path, {{{"lin", back.get()}}, {}})["step"], 11);
  EXPECT_TRUE(torch::equal(back->weight, lin->weight));
}

}  // namespace
}  // namespace hrssm::train
