#include <gtest/gtest.h>

#include "render/model_fingerprint.h"
#include "render/tiny_scene.h"

namespace hrssm::render {
namespace {

using testing::TinyScene;

TEST(ModelFingerprint, StableForTheSameData) {
  TinyScene a, b;
  EXPECT_EQ(fingerprint(a.m), fingerprint(a.m));
  EXPECT_EQ(fingerprint(a.m), fingerprint(b.m));  // same MJCF compiled twice
}

TEST(ModelFingerprint, TextureEditsChangeContentOnly) {
  TinyScene s;
  const ModelFingerprint before = fingerprint(s.m);
  s.m->tex_rgb[s.m->ntexdata - 1] ^= 0xff;  // the last byte is always sampled
  const ModelFingerprint after = fingerprint(s.m);
  EXPECT_EQ(after.layout, before.layout);
  EXPECT_NE(after.content, before.content);
}

// Sampling walks through the channels: a change of one channel everywhere is seen.
TEST(ModelFingerprint, SingleChannelEditIsSeen) {
  TinyScene s;
  const ModelFingerprint before = fingerprint(s.m);
  for (int i = 2; i < s.m->ntexdata; i += 3) s.m->tex_rgb[i] ^= 0x10;  // blue only
  EXPECT_NE(fingerprint(s.m).content, before.content);
}

TEST(ModelFingerprint, DifferentModelsDifferInLayout) {
  TinyScene plain;
  TinyScene bigger_sky(R"(<mujoco>
  <asset>
    <texture type="skybox" builtin="gradient" rgb1="0.4 0.6 0.8" rgb2="0 0 0" width="64"
             height="64"/>
  </asset>
  <worldbody>
    <geom type="plane" size="10 10 0.1"/>
    <camera pos="0 -4 1" xyaxes="1 0 0 0 0 1"/>
  </worldbody>
</mujoco>)");
  EXPECT_NE(fingerprint(plain.m).layout, fingerprint(bigger_sky.m).layout);
}

}  // namespace
}  // namespace hrssm::render
