// One version: `hrssm --version`, CHANGELOG.md and CITATION.cff all name include/hrssm/version.h's.
#include <gtest/gtest.h>

#include <regex>
#include <string>

#include "hrssm/version.h"
#include "support/program.h"

namespace {

const std::string kRoot = HRSSM_SOURCE_DIR;

TEST(Version, ProgramPrintsTheHeadersVersion) {
  const auto dir = hrssm::test_support::fresh_dir("hrssm_version");
  const auto r = hrssm::test_support::run_program("--version", dir);
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.out, std::string("hrssm ") + HRSSM_VERSION_STRING + "\n");
  EXPECT_STREQ(hrssm::version(), HRSSM_VERSION_STRING);  // the library's own report
}

TEST(Version, StringIsMajorMinorPatch) {
  EXPECT_EQ(std::string(HRSSM_VERSION_STRING), std::to_string(HRSSM_VERSION_MAJOR) + "." +
                                                   std::to_string(HRSSM_VERSION_MINOR) + "." +
                                                   std::to_string(HRSSM_VERSION_PATCH));
}

TEST(Version, ChangelogsNewestEntryIsTheVersion) {
  const std::string text = hrssm::test_support::read_all(kRoot + "/CHANGELOG.md");
  std::smatch m;
  ASSERT_TRUE(std::regex_search(text, m, std::regex(R"(\n## \[([0-9]+\.[0-9]+\.[0-9]+)\])")))
      << "CHANGELOG.md has no '## [x.y.z]' entry";
  EXPECT_EQ(m[1].str(), HRSSM_VERSION_STRING);
}

TEST(Version, CitationNamesTheVersion) {
  const std::string text = hrssm::test_support::read_all(kRoot + "/CITATION.cff");
  std::smatch m;
  ASSERT_TRUE(std::regex_search(text, m, std::regex(R"(\nversion: \"?([0-9.]+)\"?\n)"))) << "CITATION.cff has no version";
  EXPECT_EQ(m[1].str(), HRSSM_VERSION_STRING);
}

}  // namespace
