// docs/configuration.md is `hrssm config-doc`'s output, so the key table cannot drift from
// configs/configs.yaml.
#include <gtest/gtest.h>

#include <string>

#include "common/config.h"
#include "support/program.h"

namespace {

std::string generated_page() {
  const auto dir = hrssm::test_support::fresh_dir("hrssm_config_doc");
  const auto r = hrssm::test_support::run_program("config-doc", dir);
  EXPECT_EQ(r.code, 0) << r.err;
  return r.out;
}

TEST(ConfigDoc, PageIsTheGeneratedOne) {
  const std::string committed = hrssm::test_support::read_all(std::string(HRSSM_SOURCE_DIR) + "/docs/configuration.md");
  EXPECT_TRUE(committed == generated_page())
      << "docs/configuration.md differs from `hrssm config-doc`: run build/hrssm config-doc > docs/configuration.md";
}

TEST(ConfigDoc, EveryKeyHasARowWithItsDefault) {
  const std::string page = generated_page();
  const auto& defaults = hrssm::config_defaults();
  for (const auto& key : defaults.keys()) EXPECT_NE(page.find("| `" + key + "` | `"), std::string::npos) << key;
  EXPECT_NE(page.find("| `rssm.deter` | `512` | int |"), std::string::npos);
  EXPECT_NE(page.find("| `rssm.deter` | `256` | `512` |"), std::string::npos);  // the small preset's change
  EXPECT_NE(page.find("| `dyn_deter` | `rssm.deter` |"), std::string::npos);     // an alias
  for (const auto& preset : hrssm::Config::preset_names()) EXPECT_NE(page.find("### `" + preset + "`"), std::string::npos);
}

}  // namespace
