#include <gtest/gtest.h>

#include <atomic>

#include "common/error.h"
#include "distract/frame_source.h"
#include "distract/procedural_source.h"

namespace hrssm::distract {
namespace {

// A source of n clips of 4 frames (w*h*3 bytes); clips listed in `bad` fail to decode.
class FakeSource : public ClipSource {
 public:
  FakeSource(int n, std::vector<int> bad = {}) : n_(n), bad_(std::move(bad)) {}
  int size() const override { return n_; }
  std::string name(int i) const override { return "fake#" + std::to_string(i); }
  std::string key() const override { return "fake"; }
  ClipPtr load(int i, const FrameFormat& fmt) const override {
    ++loads;
    for (int b : bad_)
      if (b == i) return nullptr;
    auto c = std::make_shared<Clip>();
    c->width = fmt.width;
    c->height = fmt.height;
    c->frames.assign(4, std::vector<uint8_t>(static_cast<size_t>(fmt.width) * fmt.height * 3, uint8_t(i)));
    return c;
  }
  mutable std::atomic<int> loads{0};

 private:
  int n_;
  std::vector<int> bad_;
};

TEST(ClipCache, BoundedLruAndReuse) {
  auto src = std::make_shared<FakeSource>(6);
  const FrameFormat fmt{8, 8, false, 0};
  const size_t clip_bytes = 4 * 8 * 8 * 3;
  ClipCache cache(src, fmt, 2 * clip_bytes);  // room for two clips
  ClipPtr a = cache.get(0);
  ASSERT_TRUE(a);
  EXPECT_EQ(a->frames[0][0], 0);
  EXPECT_EQ(cache.get(0), a);  // cached: same object, no second decode
  EXPECT_EQ(src->loads.load(), 1);
  cache.get(1);
  cache.get(2);  // evicts clip 0
  EXPECT_LE(cache.cached_bytes(), 2 * clip_bytes);
  EXPECT_EQ(a->frames.size(), 4u);  // still alive for its holder
  cache.get(0);
  EXPECT_EQ(src->loads.load(), 4);
}

TEST(ClipCache, PrefetchDecodesInTheBackground) {
  auto src = std::make_shared<FakeSource>(3);
  ClipCache cache(src, FrameFormat{4, 4, false, 0}, 1 << 20);
  cache.prefetch(2);
  ClipPtr c = cache.get(2);  // waits for (or takes over) the queued decode
  ASSERT_TRUE(c);
  EXPECT_EQ(c->frames[3][0], 2);
  EXPECT_EQ(cache.decode_count(), 1);
}

TEST(ClipCache, BadClipsAreSkippedAndAllBadIsAnError) {
  auto src = std::make_shared<FakeSource>(4, std::vector<int>{1, 2});
  ClipCache cache(src, FrameFormat{4, 4, false, 0}, 1 << 20);
  EXPECT_EQ(cache.get(1), nullptr);
  EXPECT_EQ(cache.first_good_from(1), 3);
  EXPECT_EQ(cache.first_good_from(3), 3);
  EXPECT_EQ(cache.first_good_from(1, 3), 0);  // cycles within the first 3
  auto all_bad = std::make_shared<FakeSource>(2, std::vector<int>{0, 1});
  ClipCache broken(all_bad, FrameFormat{4, 4, false, 0}, 1 << 20);
  EXPECT_THROW(broken.first_good_from(0), UsageError);
}

TEST(ClipCache, SharedCachesAreReusedPerSourceAndFormat) {
  auto src = std::make_shared<ProceduralSource>(5, 2, 3);
  auto a = ClipCache::shared(src, FrameFormat{8, 8, false, 0}, 1 << 20);
  auto b = ClipCache::shared(std::make_shared<ProceduralSource>(5, 2, 3), FrameFormat{8, 8, false, 0}, 1 << 20);
  auto c = ClipCache::shared(src, FrameFormat{8, 8, true, 0}, 1 << 20);
  EXPECT_EQ(a, b);
  EXPECT_NE(a, c);
}

TEST(Procedural, DeterministicMovingAndDistinctFamilies) {
  ProceduralSource p0(0), p0b(0), p1(1);
  const FrameFormat fmt{32, 24, false, 10};
  ClipPtr a = p0.load(3, fmt), b = p0b.load(3, fmt), c = p1.load(3, fmt), d = p0.load(4, fmt);
  ASSERT_EQ(a->size(), 10);
  EXPECT_EQ(a->width, 32);
  EXPECT_EQ(a->height, 24);
  EXPECT_EQ(a->frames[0].size(), 32u * 24 * 3);
  EXPECT_EQ(a->frames, b->frames);
  EXPECT_NE(a->frames[0], c->frames[0]);
  EXPECT_NE(a->frames[0], d->frames[0]);
  // Consecutive frames differ in a good share of pixels: the background moves.
  int changed = 0;
  for (size_t i = 0; i < a->frames[0].size(); ++i) changed += a->frames[0][i] != a->frames[5][i];
  EXPECT_GT(changed, static_cast<int>(a->frames[0].size() / 5));
  // Not a constant image.
  const auto [lo, hi] = std::minmax_element(a->frames[0].begin(), a->frames[0].end());
  EXPECT_GT(*hi - *lo, 100);
}

TEST(Procedural, GreyIsTheLumaOfColour) {
  ProceduralSource p(2);
  ClipPtr rgb = p.load(0, FrameFormat{16, 16, false, 2});
  ClipPtr grey = p.load(0, FrameFormat{16, 16, true, 2});
  ASSERT_EQ(grey->channels, 1);
  ASSERT_EQ(grey->frames[1].size(), 256u);
  for (int i = 0; i < 256; ++i) {
    const auto& f = rgb->frames[1];
    const double y = 0.299 * f[3 * i] + 0.587 * f[3 * i + 1] + 0.114 * f[3 * i + 2];
    EXPECT_NEAR(grey->frames[1][i], y, 0.5 + 1e-9);
  }
}

TEST(Procedural, SourceStrings) {
  uint64_t v = 99;
  EXPECT_TRUE(ProceduralSource::parse("", v));
  EXPECT_EQ(v, 0u);
  EXPECT_TRUE(ProceduralSource::parse("procedural:12", v));
  EXPECT_EQ(v, 12u);
  EXPECT_FALSE(ProceduralSource::parse("videos/", v));
  EXPECT_THROW(ProceduralSource::parse("procedural:", v), UsageError);
  EXPECT_THROW(ProceduralSource::parse("procedural:a", v), UsageError);
}

}  // namespace
}  // namespace hrssm::distract
