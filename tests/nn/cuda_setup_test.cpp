// What the program sets before its first CUDA operation (nn/cuda_setup.h): cuBLAS's workspace
// variable, without overriding the user's, and LibTorch warnings shown once each.
#include <c10/util/Exception.h>
#include <gtest/gtest.h>

#include <cstdlib>
#include <optional>
#include <string>

#include "nn/cuda_setup.h"

namespace hrssm::nn {
namespace {

// Restores CUBLAS_WORKSPACE_CONFIG as the test found it.
class CublasVariable : public ::testing::Test {
 protected:
  void SetUp() override {
    if (const char* v = std::getenv(kCublasWorkspaceVariable)) saved_ = v;
  }
  void TearDown() override {
    if (saved_)
      ::setenv(kCublasWorkspaceVariable, saved_->c_str(), 1);
    else
      ::unsetenv(kCublasWorkspaceVariable);
  }
  static std::string current() {
    const char* v = std::getenv(kCublasWorkspaceVariable);
    return v ? v : "<unset>";
  }

 private:
  std::optional<std::string> saved_;
};

TEST_F(CublasVariable, UnsetBecomesTheDeterministicWorkspace) {
  ::unsetenv(kCublasWorkspaceVariable);
  EXPECT_EQ(set_cublas_workspace_default(), ":4096:8");
  EXPECT_EQ(current(), ":4096:8");
}

TEST_F(CublasVariable, EmptyCountsAsUnset) {
  ::setenv(kCublasWorkspaceVariable, "", 1);
  EXPECT_EQ(set_cublas_workspace_default(), ":4096:8");
  EXPECT_EQ(current(), ":4096:8");
}

TEST_F(CublasVariable, TheUsersValueWins) {
  ::setenv(kCublasWorkspaceVariable, ":16:8", 1);
  EXPECT_EQ(set_cublas_workspace_default(), ":16:8");
  EXPECT_EQ(current(), ":16:8");
}

size_t count(const std::string& text, const std::string& what) {
  size_t n = 0;
  for (size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

TEST(LibTorchWarnings, EachDistinctMessageIsPrintedOnce) {
  print_each_warning_once();
  print_each_warning_once();  // idempotent
  const long long before = swallowed_warning_repeats();
  ::testing::internal::CaptureStderr();
  for (int i = 0; i < 5; ++i) TORCH_WARN("hrssm test warning A");
  TORCH_WARN("hrssm test warning B");
  const std::string err = ::testing::internal::GetCapturedStderr();
  EXPECT_EQ(count(err, "hrssm test warning A"), 1u) << err;
  EXPECT_EQ(count(err, "hrssm test warning B"), 1u) << err;
  EXPECT_EQ(count(err, "LibTorch warning (shown once)"), 2u) << err;
  EXPECT_EQ(swallowed_warning_repeats() - before, 4);
}

}  // namespace
}  // namespace hrssm::nn
