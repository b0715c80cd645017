#include <gtest/gtest.h>

#include <filesystem>

#include "common/error.h"
#include "distract/media_source.h"
#include "test_util.h"
#include "support/media.h"

namespace hrssm::distract {
namespace {

using test_support::ScratchDir;

// The UsageError message of f(), or "" when it does not throw one.
template <class F>
std::string usage_error(F f) {
  try {
    f();
  } catch (const UsageError& e) {
    return e.what();
  }
  return "";
}

TEST(MediaSource, DecodesFrameCountAndSize) {
  HRSSM_SKIP_WITHOUT_MEDIA();
  ScratchDir dir("decode");
  testing::write_video(dir.file("a.mp4"), 48, 32, 12, 0);
  testing::write_video(dir.file("b.mkv"), 32, 32, 7, 1);
  MediaSource src(dir.str(), ClipLayout::Clips);
  ASSERT_EQ(src.size(), 2);
  ClipPtr a = src.load(0, FrameFormat{64, 64, false, 0});
  ASSERT_TRUE(a);
  EXPECT_EQ(a->size(), 12);
  EXPECT_EQ(a->width, 64);
  EXPECT_EQ(a->height, 64);
  EXPECT_EQ(a->channels, 3);
  EXPECT_EQ(a->frames[0].size(), 64u * 64 * 3);
  ClipPtr b = src.load(1, FrameFormat{16, 16, true, 5});
  EXPECT_EQ(b->size(), 5);  // max_frames
  EXPECT_EQ(b->channels, 1);
  EXPECT_EQ(b->frames[0].size(), 256u);
  // Colour survives the encode: frame 0 background is about (40, 60, 90).
  const uint8_t* px = a->frames[0].data();
  EXPECT_NEAR(px[0], 40, 12);
  EXPECT_NEAR(px[1], 60, 12);
  EXPECT_NEAR(px[2], 90, 12);
}

TEST(MediaSource, ImageFoldersAreClipsOrStills) {
  HRSSM_SKIP_WITHOUT_MEDIA();
  ScratchDir dir("images");
  testing::write_png_image(dir.file("a.png"), 20, 10, 255, 0, 0);
  testing::write_png_image(dir.file("b.png"), 20, 10, 0, 255, 0);
  std::filesystem::create_directories(dir.file("seq"));
  for (int i = 0; i < 3; ++i) testing::write_png_image(dir.file("seq/" + std::to_string(i) + ".png"), 8, 8, 0, 0, 80 * i);
  MediaSource clips(dir.str(), ClipLayout::Clips);
  ASSERT_EQ(clips.size(), 2);  // top-level images, and the sub-folder
  EXPECT_EQ(clips.load(0, FrameFormat{4, 4, false, 0})->size(), 2);
  ClipPtr seq = clips.load(1, FrameFormat{4, 4, false, 0});
  ASSERT_EQ(seq->size(), 3);
  EXPECT_EQ(seq->frames[2][2], 160);  // sorted order: 2.png last
  MediaSource stills(dir.str(), ClipLayout::Stills);
  EXPECT_EQ(stills.size(), 5);
  ClipPtr red = stills.load(0, FrameFormat{4, 4, false, 1});
  EXPECT_EQ(red->frames[0][0], 255);
  EXPECT_EQ(red->frames[0][1], 0);
}

TEST(MediaSource, MissingPathNamesIt) {
  const std::string msg = usage_error([] { MediaSource("/no/such/hrssm_folder", ClipLayout::Clips); });
  EXPECT_NE(msg.find("/no/such/hrssm_folder"), std::string::npos) << msg;
}

TEST(MediaSource, EmptyFolderAndUnsupportedFilesAreErrors) {
  ScratchDir dir("empty");
  std::string msg = usage_error([&] { MediaSource(dir.str(), ClipLayout::Clips); });
  EXPECT_NE(msg.find(dir.str()), std::string::npos) << msg;
  EXPECT_NE(msg.find("no media"), std::string::npos) << msg;
  testing::write_text(dir.file("notes.txt"), "not a video");  // unsupported format: ignored
  msg = usage_error([&] { MediaSource(dir.str(), ClipLayout::Clips); });
  EXPECT_NE(msg.find("no media"), std::string::npos) << msg;
}

TEST(MediaSource, SingleBadFilesAreErrorsNamingThem) {
  ScratchDir dir("bad");
  testing::write_text(dir.file("fake.mp4"), "this is text, not a video");
  testing::write_text(dir.file("zero.mp4"), "");
  testing::write_text(dir.file("notes.txt"), "hello");
  for (const char* name : {"fake.mp4", "zero.mp4", "notes.txt"}) {
    const std::string path = dir.file(name);
    const std::string msg = usage_error([&] { MediaSource(path, ClipLayout::Clips); });
    EXPECT_NE(msg.find(path), std::string::npos) << name << ": " << msg;
  }
  // A folder where nothing decodes lists the bad files.
  const std::string msg = usage_error([&] { MediaSource(dir.str(), ClipLayout::Clips); });
  EXPECT_NE(msg.find("fake.mp4"), std::string::npos) << msg;
  EXPECT_NE(msg.find("zero.mp4"), std::string::npos) << msg;
}

TEST(MediaSource, FolderWithSomeBadFilesSkipsThem) {
  HRSSM_SKIP_WITHOUT_MEDIA();
  ScratchDir dir("mixed");
  testing::write_video(dir.file("good.mp4"), 32, 32, 6, 2);
  testing::write_text(dir.file("corrupt.mp4"), std::string(4096, 'x'));
  testing::write_text(dir.file("empty.webm"), "");
  ::testing::internal::CaptureStderr();
  MediaSource src(dir.str(), ClipLayout::Clips);
  const std::string err = ::testing::internal::GetCapturedStderr();
  ASSERT_EQ(src.size(), 1);
  EXPECT_NE(src.name(0).find("good.mp4"), std::string::npos);
  EXPECT_NE(err.find("corrupt.mp4"), std::string::npos) << err;
  EXPECT_NE(err.find("empty.webm"), std::string::npos) << err;
  EXPECT_EQ(src.load(0, FrameFormat{16, 16, false, 0})->size(), 6);
}

TEST(MediaSource, OpenSourceChoosesProceduralOrFiles) {
  EXPECT_EQ(open_source("procedural:3", ClipLayout::Clips)->key(), "procedural:3/16x250");
  EXPECT_EQ(open_source("procedural", ClipLayout::Clips)->key(), "procedural:0/16x250");
  EXPECT_EQ(open_source("procedural", ClipLayout::Stills)->size(), 100);
  EXPECT_THROW(open_source("/no/such/dir/x", ClipLayout::Clips), UsageError);
}

}  // namespace
}  // namespace hrssm::distract

namespace hrssm::distract {
namespace {

TEST(MediaSource, OpenedFoldersAreShared) {
  HRSSM_SKIP_WITHOUT_MEDIA();
  ScratchDir dir("shared");
  testing::write_png_image(dir.file("a.png"), 8, 8, 1, 2, 3);
  auto a = open_source(dir.str(), ClipLayout::Stills);
  auto b = open_source(dir.str(), ClipLayout::Stills);
  auto c = open_source(dir.str(), ClipLayout::Clips);
  EXPECT_EQ(a, b);  // listed and probed once
  EXPECT_NE(a, c);
}

}  // namespace
}  // namespace hrssm::distract

namespace hrssm::distract {
namespace {

TEST(MediaSource, ZeroFrameVideoIsAnErrorNamingIt) {
  HRSSM_SKIP_WITHOUT_MEDIA();
  ScratchDir dir("zero_frames");
  const std::string path = dir.file("nothing.mp4");
  try {
    testing::write_video(path, 32, 32, 0, 0);  // a valid container with no frame
  } catch (const std::exception&) {
  }
  ASSERT_TRUE(std::filesystem::exists(path));
  const std::string msg = usage_error([&] { MediaSource(path, ClipLayout::Clips); });
  EXPECT_NE(msg.find(path), std::string::npos) << msg;
  testing::write_video(dir.file("ok.mp4"), 32, 32, 3, 0);
  ::testing::internal::CaptureStderr();
  MediaSource folder(dir.str(), ClipLayout::Clips);  // the good file is used, the empty one skipped
  const std::string err = ::testing::internal::GetCapturedStderr();
  EXPECT_EQ(folder.size(), 1);
  EXPECT_NE(err.find("nothing.mp4"), std::string::npos) << err;
}

}  // namespace
}  // namespace hrssm::distract
