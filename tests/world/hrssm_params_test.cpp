// Parameter counts of the paper-size HRSSM (docs/spec.md §10), A = 6.
#include <gtest/gtest.h>
#include <torch/torch.h>

#include "world/world_model.h"

namespace hrssm::world {
namespace {

TEST(HrssmParams, PaperSizeMatchesSpecSection10) {
  WorldModel model(WorldModelOptions::paper(6, "hrssm"));
  const auto c = model.named_parameter_counts();
  EXPECT_EQ(c.at("encoder"), 690624);
  EXPECT_EQ(c.at("rssm"), 5778944);
  EXPECT_EQ(c.at("projection"), 49152);
  EXPECT_EQ(c.at("reward"), 1181439);
  EXPECT_EQ(c.at("cont"), 1051137);
  int64_t online = 0;
  for (const auto& [k, v] : c) online += v;
  EXPECT_EQ(online, 8751296);  // "WM online 8.75 M"
  const auto t = model.target_parameter_counts();
  EXPECT_EQ(t.at("target_encoder"), 690624);
  EXPECT_EQ(t.at("target_rssm") + t.at("target_projection"), 5828096);  // "target RSSM 5.83 M"
  // + actor 1,056,780 + critic 1,181,439 = 10.99 M trainable; + targets = 17.51 M.
  EXPECT_EQ(online + 1056780 + 1181439, 10989515);
  EXPECT_EQ(online + 1056780 + 1181439 + t.at("target_encoder") + 5828096, 17508235);
}

}  // namespace
}  // namespace hrssm::world
