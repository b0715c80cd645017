#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "common/error.h"
#include "io/image.h"
#include "io/video_reader.h"
#include "io/video_writer.h"
#include "support/media.h"
#include "support/scratch_files.h"

namespace hrssm::io {
namespace {

using test_support::ScratchDir;

constexpr int kSize = 64, kFrames = 16, kSquare = 16;
constexpr uint8_t kBackground[3] = {30, 40, 50};
constexpr uint8_t kSquareColour[3] = {220, 60, 40};

int square_x(int frame) { return 4 + 2 * frame; }
constexpr int kSquareY = 20;

// Frame t: a kSquare x kSquare square at (square_x(t), kSquareY) on a flat background.
Image moving_square(int t) {
  Image img(kSize, kSize, 3);
  for (int y = 0; y < kSize; ++y) {
    for (int x = 0; x < kSize; ++x) {
      const bool in = x >= square_x(t) && x < square_x(t) + kSquare && y >= kSquareY &&
                      y < kSquareY + kSquare;
      for (int c = 0; c < 3; ++c) img.pixel(x, y)[c] = in ? kSquareColour[c] : kBackground[c];
    }
  }
  return img;
}

std::string write_square_video(const ScratchDir& dir, const std::string& name) {
  const std::string path = dir.file(name);
  VideoWriter w(path, kSize, kSize, 10.0);
  for (int t = 0; t < kFrames; ++t) w.write(moving_square(t).data.data());
  w.close();
  EXPECT_EQ(w.frames_written(), kFrames);
  return path;
}

// Mean of channel c over [x0, x1) x [y0, y1).
double region_mean(const Image& img, int x0, int y0, int x1, int y1, int c) {
  double s = 0;
  for (int y = y0; y < y1; ++y)
    for (int x = x0; x < x1; ++x) s += img.pixel(x, y)[c];
  return s / ((x1 - x0) * (y1 - y0));
}

template <class F>
std::string usage_error_text(F&& f) {
  try {
    f();
  } catch (const UsageError& e) {
    return e.what();
  }
  return "";
}

TEST(Video, MovingSquareSurvivesEncodeAndDecode) {
  HRSSM_SKIP_WITHOUT_MEDIA();
  ScratchDir dir;
  const std::string path = write_square_video(dir, "square.mp4");
  VideoReader r(path);
  EXPECT_EQ(r.frame_count_hint(), kFrames);
  EXPECT_NEAR(r.fps(), 10.0, 1e-6);
  EXPECT_EQ(r.width(), kSize);
  EXPECT_EQ(r.channels(), 3);
  const std::vector<Image> frames = r.read_all();
  ASSERT_EQ(int(frames.size()), kFrames);
  for (int t = 0; t < kFrames; ++t) {
    const Image& f = frames[t];
    ASSERT_EQ(f.width, kSize);
    ASSERT_EQ(f.height, kSize);
    ASSERT_EQ(f.channels, 3);
    const int x = square_x(t);
    for (int c = 0; c < 3; ++c) {  // interiors, away from chroma-subsampled edges
      EXPECT_NEAR(region_mean(f, x + 3, kSquareY + 3, x + kSquare - 3, kSquareY + kSquare - 3, c),
                  kSquareColour[c], 8.0) << "frame " << t << " channel " << c;
      EXPECT_NEAR(region_mean(f, 0, 44, kSize, kSize, c), kBackground[c], 6.0);
    }
  }
}

TEST(Video, WriterPrefersH264) {
  HRSSM_SKIP_WITHOUT_MEDIA();
  ScratchDir dir;
  VideoWriter w(dir.file("a.mp4"), 64, 64, 30);
  EXPECT_TRUE(w.codec_name() == "libx264" || w.codec_name() == "mpeg4") << w.codec_name();
}

TEST(Video, ResizedGreyscaleDecode) {
  HRSSM_SKIP_WITHOUT_MEDIA();
  ScratchDir dir;
  const std::string path = write_square_video(dir, "square.mp4");
  VideoReadOptions opt;
  opt.width = 32;
  opt.height = 32;
  opt.grayscale = true;
  const std::vector<Image> frames = read_video(path, opt);
  ASSERT_EQ(int(frames.size()), kFrames);
  const double luma = 0.299 * kSquareColour[0] + 0.587 * kSquareColour[1] +
                      0.114 * kSquareColour[2];
  for (int t = 0; t < kFrames; ++t) {
    ASSERT_EQ(frames[t].width, 32);
    ASSERT_EQ(frames[t].channels, 1);
    const int x = square_x(t) / 2;  // the square covers [x, x + 8) x [10, 18) at half size
    EXPECT_NEAR(region_mean(frames[t], x + 2, 12, x + 6, 16, 0), luma, 8.0) << "frame " << t;
  }
}

// yuv420p stores limited-range luma (16..235); decoding to RGB or to ffmpeg's full-range gray must
// undo that, so flat grey frames come back at their own level, black and white included.
TEST(Video, FlatGreyLevelsRoundTripInRgbAndGreyscale) {
  HRSSM_SKIP_WITHOUT_MEDIA();
  ScratchDir dir;
  VideoReadOptions grey;
  grey.grayscale = true;
  for (int level : {0, 16, 128, 235, 255}) {
    const std::string path = dir.file("flat" + std::to_string(level) + ".mp4");
    {
      VideoWriter w(path, 32, 32, 10);
      Image f(32, 32, 3);
      std::fill(f.data.begin(), f.data.end(), static_cast<uint8_t>(level));
      for (int i = 0; i < 3; ++i) w.write(f.data.data());
    }
    const Image rgb = read_video(path).at(0);
    const Image g = read_video(path, grey).at(0);
    EXPECT_NEAR(rgb.pixel(16, 16)[0], level, 2);
    EXPECT_NEAR(rgb.pixel(16, 16)[2], level, 2);
    EXPECT_NEAR(g.pixel(16, 16)[0], level, 2) << "level " << level;
  }
}

TEST(Video, StreamingAndFrameLimits) {
  HRSSM_SKIP_WITHOUT_MEDIA();
  ScratchDir dir;
  const std::string path = write_square_video(dir, "square.mkv");  // another container
  EXPECT_EQ(read_video(path, {}, 5).size(), 5u);
  VideoReader r(path);
  Image f;
  int n = 0;
  while (r.next(f)) ++n;
  EXPECT_EQ(n, kFrames);
  EXPECT_FALSE(r.next(f));
  EXPECT_TRUE(r.read_all().empty());
}

TEST(Video, AviContainerRoundTrips) {
  HRSSM_SKIP_WITHOUT_MEDIA();
  ScratchDir dir;
  const std::string path = write_square_video(dir, "square.avi");
  const std::vector<Image> frames = read_video(path);
  ASSERT_EQ(int(frames.size()), kFrames);
  const int x = square_x(kFrames - 1);
  EXPECT_NEAR(region_mean(frames.back(), x + 3, kSquareY + 3, x + 13, kSquareY + 13, 0),
              kSquareColour[0], 8.0);
}

// A single .jpg/.png goes through the image2 muxer; the reader takes it back through image2.
TEST(Video, StillImagesThroughTheWriterAndReader) {
  HRSSM_SKIP_WITHOUT_MEDIA();
  ScratchDir dir;
  const Image img = moving_square(5);
  for (const char* name : {"still.jpg", "still.png"}) {
    const std::string path = dir.file(name);
    {
      VideoWriter w(path, kSize, kSize, 1);
      w.write(moving_square(0).data.data());
      w.write(img.data.data());  // replaces the first
      w.close();
    }
    const std::vector<Image> frames = read_video(path);
    ASSERT_EQ(frames.size(), 1u) << name;
    const int x = square_x(5);
    for (int c = 0; c < 3; ++c) {
      EXPECT_NEAR(region_mean(frames[0], x + 3, kSquareY + 3, x + 13, kSquareY + 13, c),
                  kSquareColour[c], 6.0) << name;
    }
  }
  // PNG is lossless and RGB: exact, and odd sizes are fine.
  EXPECT_EQ(read_video(dir.file("still.png"))[0].data, img.data);
  VideoWriter odd(dir.file("odd.png"), 7, 5, 1);
  EXPECT_EQ(odd.codec_name(), "png");
}

TEST(Video, WebmUsesTheContainersCodec) {
  HRSSM_SKIP_WITHOUT_MEDIA();
  ScratchDir dir;
  const std::string path = dir.file("square.webm");
  std::string codec;
  try {
    VideoWriter w(path, kSize, kSize, 10);
    codec = w.codec_name();
    for (int t = 0; t < kFrames; ++t) w.write(moving_square(t).data.data());
    w.close();
  } catch (const UsageError& e) {
    GTEST_SKIP() << "no webm encoder in this FFmpeg: " << e.what();
  }
  EXPECT_TRUE(codec.find("vp") != std::string::npos || codec.find("av1") != std::string::npos)
      << codec;
  const std::vector<Image> frames = read_video(path);
  ASSERT_EQ(int(frames.size()), kFrames);
  const int x = square_x(8);
  EXPECT_NEAR(region_mean(frames[8], x + 3, kSquareY + 3, x + 13, kSquareY + 13, 0),
              kSquareColour[0], 10.0);
}

TEST(Video, PngDecodesAsOneExactFrame) {
  HRSSM_SKIP_WITHOUT_MEDIA();
  ScratchDir dir;
  const Image img = moving_square(3);
  const std::string path = dir.file("still%d.png");  // '%' must not turn into a pattern
  write_png(path, img);
  EXPECT_EQ(VideoReader(path).frame_count_hint(), 1);
  const std::vector<Image> frames = read_video(path);
  ASSERT_EQ(frames.size(), 1u);
  EXPECT_EQ(frames[0].data, img.data);
}

// swscale wrote whole SIMD blocks past the end of a frame's rows (24 bytes after an 8x8 RGB
// frame; fuzz/fuzz_media, fuzz/regressions/media), so frames are converted into FFmpeg's padded
// buffers and copied out row by row. Odd widths, RGB and grey, check that copy exactly (the
// overrun itself hit memory that no sanitizer watches: uninstrumented FFmpeg code).
TEST(Video, OddSizedStillsDecodeExactlyThroughThePaddedConversion) {
  HRSSM_SKIP_WITHOUT_MEDIA();
  ScratchDir dir;
  for (const int w : {1, 5, 8, 13, 33}) {
    Image img(w, 3, 3);
    for (size_t i = 0; i < img.data.size(); ++i) img.data[i] = static_cast<uint8_t>(i * 29 + w);
    const std::string path = dir.file("odd" + std::to_string(w) + ".png");
    write_png(path, img);
    const std::vector<Image> frames = read_video(path);
    ASSERT_EQ(frames.size(), 1u);
    EXPECT_EQ(frames[0].data, img.data) << "width " << w;
    VideoReadOptions grey;
    grey.grayscale = true;
    const std::vector<Image> grey_frames = read_video(path, grey);
    ASSERT_EQ(grey_frames.size(), 1u);
    const Image expected = to_grayscale(img);  // swscale's rounding may differ by one level
    ASSERT_EQ(grey_frames[0].data.size(), expected.data.size());
    for (size_t i = 0; i < expected.data.size(); ++i)
      EXPECT_NEAR(grey_frames[0].data[i], expected.data[i], 1) << "width " << w << " byte " << i;
  }
}

TEST(Video, ReaderErrorsNameTheFile) {
  HRSSM_SKIP_WITHOUT_MEDIA();
  ScratchDir dir;
  const std::string missing = dir.file("missing.mp4");
  const std::string text = dir.write_text("notes.mp4", "this is plain text, not a video\n");
  const std::string empty = dir.write_text("empty.mp4", "");
  for (const std::string& p : {missing, text, empty, dir.str()}) {
    const std::string msg = usage_error_text([&] { VideoReader r(p); });
    EXPECT_NE(msg.find(p), std::string::npos) << "path " << p << " message '" << msg << "'";
  }
  EXPECT_NE(usage_error_text([&] { VideoReader r(missing); }).find("not found"), std::string::npos);
  VideoReadOptions half;
  half.width = 32;
  EXPECT_THROW(VideoReader(missing, half), UsageError);
}

TEST(Video, WriterErrors) {
  HRSSM_SKIP_WITHOUT_MEDIA();
  ScratchDir dir;
  const std::string bad = dir.file("no/such/folder/out.mp4");
  EXPECT_NE(usage_error_text([&] { VideoWriter w(bad, 64, 64, 10); }).find(bad), std::string::npos);
  EXPECT_THROW(VideoWriter(dir.file("odd.mp4"), 63, 64, 10), UsageError);
  EXPECT_THROW(VideoWriter(dir.file("fps.mp4"), 64, 64, 0), UsageError);
  VideoWriter w(dir.file("closed.mp4"), 64, 64, 10);
  w.write(moving_square(0).data.data());
  w.close();
  w.close();  // idempotent
  EXPECT_THROW(w.write(moving_square(1).data.data()), UsageError);
  EXPECT_EQ(read_video(dir.file("closed.mp4")).size(), 1u);
}

TEST(ListMedia, SortedMediaFilesOnly) {
  ScratchDir dir;
  for (const char* name : {"b.mp4", "a.webm", "C.PNG", "d.jpeg", "e.txt", "f.mkv", "g.avi",
                           "h.mov", "i.jpg", "j"}) {
    dir.write_text(name, "x");
  }
  std::filesystem::create_directory(dir.file("k.mp4"));  // a folder, not a file
  const std::vector<std::string> got = list_media(dir.str());
  std::vector<std::string> want;
  for (const char* name : {"C.PNG", "a.webm", "b.mp4", "d.jpeg", "f.mkv", "g.avi", "h.mov",
                           "i.jpg"}) {
    want.push_back(dir.file(name));
  }
  EXPECT_EQ(got, want);
  EXPECT_THROW(list_media(dir.file("nope")), UsageError);
}

// The file appears under its name only when complete; a writer abandoned by an error leaves
// nothing (common/atomic_file.h: a killed process leaves at most a hidden temporary).
TEST(VideoWriter, TheFileAppearsOnlyWhenComplete) {
  HRSSM_SKIP_WITHOUT_MEDIA();
  ScratchDir dir;
  const std::string path = dir.file("clip.mp4");
  {
    VideoWriter w(path, kSize, kSize, 10.0);
    for (int t = 0; t < 4; ++t) w.write(moving_square(t).data.data());
    EXPECT_FALSE(std::filesystem::exists(path));  // still under the temporary name
    w.close();
  }
  EXPECT_EQ(VideoReader(path).read_all().size(), 4u);
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(dir.str()), {}), 1);

  const std::string abandoned = dir.file("abandoned.mp4");
  try {
    VideoWriter w(abandoned, kSize, kSize, 10.0);
    w.write(moving_square(0).data.data());
    throw std::runtime_error("the episode failed");
  } catch (const std::runtime_error&) {
  }
  EXPECT_FALSE(std::filesystem::exists(abandoned));
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(dir.str()), {}), 1);  // no temporary either
}

}  // namespace
}  // namespace hrssm::io
