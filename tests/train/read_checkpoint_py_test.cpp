// scripts/read_checkpoint.py against files the C++ side writes: a checkpoint and a policy file
// (both written by train::save_checkpoint). Skipped where no python3 can import torch.
#include <gtest/gtest.h>

#include <torch/torch.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <sys/wait.h>
#include <unistd.h>

#include "support/scratch_files.h"
#include "train/checkpoint.h"

namespace hrssm::train {
namespace {

namespace fs = std::filesystem;

struct Result {
  int code = -1;
  std::string out;
};

Result run(const std::string& command) {
  Result r;
  FILE* pipe = popen((command + " 2>&1").c_str(), "r");
  if (!pipe) return r;
  std::array<char, 4096> buf{};
  size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), pipe)) > 0) r.out.append(buf.data(), n);
  const int status = pclose(pipe);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

// The first python3 that imports torch (a virtualenv's python3 on PATH may lack the Debian
// package that /usr/bin/python3 has); empty when none does.
std::string python_with_torch() {
  static const std::string found = [] {
    for (const char* python : {"python3", "/usr/bin/python3"})
      if (run(std::string(python) + " -c 'import torch'").code == 0) return std::string(python);
    return std::string();
  }();
  return found;
}

std::string script() { return std::string(HRSSM_SOURCE_DIR) + "/scripts/read_checkpoint.py"; }

class ReadCheckpointPy : public ::testing::Test {
 protected:
  void SetUp() override {
    python_ = python_with_torch();
    if (python_.empty()) GTEST_SKIP() << "no python3 with torch (Debian: apt-get install python3-torch)";
    dir_ = fs::temp_directory_path() / ("hrssm_read_checkpoint_py_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override {
    if (!dir_.empty()) fs::remove_all(dir_);
  }
  Result read(const std::string& file, const std::string& args) {
    return run(python_ + " " + script() + " '" + file + "' " + args);
  }
  std::string python_;
  fs::path dir_;
};

TEST_F(ReadCheckpointPy, TensorsByTheirCppNamesMetaAndOptimiserState) {
  torch::manual_seed(5);
  torch::nn::Sequential net(torch::nn::Linear(3, 4), torch::nn::LayerNorm(torch::nn::LayerNormOptions({4})));
  torch::optim::Adam adam(net->parameters(), torch::optim::AdamOptions(1e-3));
  net->forward(torch::randn({2, 3})).sum().backward();
  adam.step();
  torch::nn::Linear big(256, 256);  // a 260 kB archive: the script's CRC runs as parallel lanes
  const std::string path = (dir_ / "checkpoint.pt").string();
  save_checkpoint(path, {{{"net", net.ptr().get()}, {"big", big.ptr().get()}}, {{"adam", &adam}}},
                  {{"frames", 1234}, {"agent", "hrssm"}});

  const Result result = read(path, "--tensor net/0.weight --tensor adam/param_groups.param_groups/size");
  ASSERT_EQ(result.code, 0) << result.out;
  const auto j = nlohmann::json::parse(result.out);
  const auto& weight = j["tensors"]["net/0.weight"];
  EXPECT_EQ(weight["shape"], nlohmann::json({4, 3}));
  EXPECT_EQ(weight["dtype"], "float32");
  const torch::Tensor w = net->named_parameters()["0.weight"].contiguous();
  ASSERT_EQ(weight["values"].size(), 12u);
  for (int i = 0; i < 12; ++i) EXPECT_EQ(weight["values"][i].get<float>(), w.data_ptr<float>()[i]) << i;
  EXPECT_EQ(j["tensors"]["adam/param_groups.param_groups/size"]["values"][0], 1);  // one parameter group
  EXPECT_EQ(j["meta"]["frames"], 1234);
  EXPECT_EQ(j["meta"]["agent"], "hrssm");
  // Every part with its tensor count: 4 parameters of net, 2 of big; Adam's step, exp_avg and
  // exp_avg_sq per parameter of net (4 x 3) beside its param-group sizes.
  EXPECT_EQ(j["parts"]["module/net"], nlohmann::json({{"tensors", 4}, {"values", 24}}));
  EXPECT_EQ(j["parts"]["module/big"], nlohmann::json({{"tensors", 2}, {"values", 65792}}));
  EXPECT_GE(j["parts"]["optimizer/adam"]["tensors"].get<int>(), 12);
}

TEST_F(ReadCheckpointPy, PolicyFileReadsAndDamagedFilesExitTwo) {
  torch::nn::Linear lin(2, 2);
  const std::string path = (dir_ / "policy.hrssm").string();
  save_checkpoint(path, {{{"actor", lin.ptr().get()}}, {}}, {{"policy_format", 1}});
  const Result bias = read(path, "--tensor actor/bias");
  ASSERT_EQ(bias.code, 0) << bias.out;
  const auto j = nlohmann::json::parse(bias.out);
  EXPECT_EQ(j["tensors"]["actor/bias"]["values"][1].get<float>(), lin->bias[1].item<float>());
  EXPECT_EQ(j["meta"]["policy_format"], 1);

  std::string bytes = test_support::read_all(path);
  bytes[bytes.size() / 2] ^= 0x10;  // a flipped bit inside the archive: the CRC-32C catches it
  std::ofstream(path, std::ios::binary | std::ios::trunc) << bytes;
  const Result corrupt = read(path, "");
  EXPECT_EQ(corrupt.code, 2) << corrupt.out;
  EXPECT_NE(corrupt.out.find("is corrupt"), std::string::npos) << corrupt.out;

  std::ofstream(path, std::ios::binary | std::ios::trunc) << "not a checkpoint";
  const Result foreign = read(path, "");
  EXPECT_EQ(foreign.code, 2);
  EXPECT_NE(foreign.out.find("is not an hrssm checkpoint"), std::string::npos) << foreign.out;
  EXPECT_EQ(read((dir_ / "missing.pt").string(), "").code, 2);
}

}  // namespace
}  // namespace hrssm::train
