#include <gtest/gtest.h>

#include "common/error.h"
#include "distract/keying.h"
#include "env/env.h"
#include "env/visual_style.h"

namespace hrssm::distract {
namespace {

TEST(Keying, BlueKeyIsTheStrictReferenceRule) {
  // (r, g, b, expected): B > G and B > R, both strict.
  const struct { uint8_t r, g, b; bool bg; } cases[] = {
      {10, 20, 30, true},  {30, 20, 30, false}, {10, 30, 30, false}, {30, 30, 30, false},
      {0, 0, 1, true},     {200, 10, 199, false}, {51, 102, 204, true}, {179, 128, 76, false},
  };
  std::vector<uint8_t> img;
  for (const auto& c : cases) img.insert(img.end(), {c.r, c.g, c.b});
  BackgroundKey key(KeyRule::Blue, true);
  std::vector<uint8_t> mask;
  key.mask(img.data(), nullptr, static_cast<int>(std::size(cases)), mask);
  for (size_t i = 0; i < std::size(cases); ++i) EXPECT_EQ(mask[i], cases[i].bg) << "case " << i;
}

TEST(Keying, HsvOfTheRenderedGreenScreen) {
  double h, s, v;
  rgb_to_hsv(51, 204, 51, h, s, v);  // (0.2, 0.8, 0.2) rendered
  EXPECT_DOUBLE_EQ(h, 120.0);
  EXPECT_NEAR(s, 191.25, 1e-9);
  EXPECT_DOUBLE_EQ(v, 204.0);
  EXPECT_TRUE(green_key(51, 204, 51));
  rgb_to_hsv(255, 0, 0, h, s, v);
  EXPECT_DOUBLE_EQ(h, 0.0);
  rgb_to_hsv(0, 0, 255, h, s, v);
  EXPECT_DOUBLE_EQ(h, 240.0);
  rgb_to_hsv(255, 0, 255, h, s, v);
  EXPECT_DOUBLE_EQ(h, 300.0);
}

TEST(Keying, GreenKeyBounds) {
  EXPECT_FALSE(green_key(51, 76, 102));   // the stock blue-grey floor, H = 210
  EXPECT_FALSE(green_key(10, 60, 10));    // V = 60 < 70: dark shadow survives
  EXPECT_TRUE(green_key(10, 70, 10));     // V = 70 exactly
  EXPECT_FALSE(green_key(150, 200, 150)); // S = 63.75 < 80
  EXPECT_TRUE(green_key(0, 200, 150));    // H = 165
  EXPECT_FALSE(green_key(0, 204, 255));   // B max: H = 192 > 185
  EXPECT_TRUE(green_key(0, 240, 250));    // B max: H = 182.4
  EXPECT_FALSE(green_key(200, 200, 0));   // H = 60 (yellow)
  // Boundary H = 100: G max, 60 (B - R) / d = -20 -> R = 80, G = 240, B = 0.
  EXPECT_TRUE(green_key(80, 240, 0));
  EXPECT_FALSE(green_key(84, 240, 0));    // H = 99
}

TEST(Keying, ReplaceBackgroundGreyAndColour) {
  std::vector<uint8_t> rgb{1, 2, 3, 4, 5, 6};
  const std::vector<uint8_t> mask{1, 0};
  const std::vector<uint8_t> grey{9, 8};
  replace_background(rgb.data(), mask.data(), grey.data(), 1, 2);
  EXPECT_EQ(rgb, (std::vector<uint8_t>{9, 9, 9, 4, 5, 6}));
  const std::vector<uint8_t> colour{7, 7, 7, 10, 11, 12};
  const std::vector<uint8_t> mask2{0, 1};
  replace_background(rgb.data(), mask2.data(), colour.data(), 3, 2);
  EXPECT_EQ(rgb, (std::vector<uint8_t>{9, 9, 9, 10, 11, 12}));
}

const char* kTinyModel = R"(
<mujoco>
  %ASSETS%
  <worldbody>
    <geom name="floor" type="plane" size="1 1 .1" material="grid"/>
    <geom name="wall" type="plane" size="1 1 .1" pos="0 1 0" zaxis="0 -1 0" material="decoration"/>
    <body name="box" pos="0 0 .2">
      <geom name="box" type="box" size=".1 .1 .1" material="self"/>
    </body>
  </worldbody>
</mujoco>)";

TEST(Keying, SegmentationKeyUsesSkyAndFloorOnly) {
  std::string xml = kTinyModel;
  xml.replace(xml.find("%ASSETS%"), 8, env::common_assets_xml(env::VisualStyle::standard()));
  mjModel* m = env::compile_mjcf(xml);
  const auto floor = floor_geoms(m);
  ASSERT_EQ(floor.size(), 3u);
  EXPECT_EQ(floor, (std::vector<uint8_t>{1, 0, 0}));  // the decoration wall is not floor

  const std::vector<int32_t> seg{-1, 0, 1, 2, -2, 7};
  const std::vector<uint8_t> rgb(3 * seg.size(), 0);
  std::vector<uint8_t> mask;
  BackgroundKey with_floor(KeyRule::Segmentation, true);
  with_floor.bind(m);
  with_floor.mask(rgb.data(), seg.data(), 6, mask);
  EXPECT_EQ(mask, (std::vector<uint8_t>{1, 1, 0, 0, 0, 0}));
  BackgroundKey sky_only(KeyRule::Segmentation, false);
  sky_only.bind(m);
  sky_only.mask(rgb.data(), seg.data(), 6, mask);
  EXPECT_EQ(mask, (std::vector<uint8_t>{1, 0, 0, 0, 0, 0}));
  EXPECT_THROW(sky_only.mask(rgb.data(), nullptr, 6, mask), std::logic_error);
  mj_deleteModel(m);
}

TEST(Keying, ParseRule) {
  EXPECT_EQ(parse_key_rule("blue"), KeyRule::Blue);
  EXPECT_EQ(parse_key_rule("segmentation"), KeyRule::Segmentation);
  EXPECT_EQ(parse_key_rule("green"), KeyRule::Green);
  EXPECT_THROW(parse_key_rule("red"), UsageError);
}

}  // namespace
}  // namespace hrssm::distract
