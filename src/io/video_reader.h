// Decoding video (and single image) files into 8-bit frames (io layer).
//
// Anything FFmpeg can demux and decode: mp4, mkv, avi, webm, mov, ..., and single png/jpg files
// through the image2 demuxer (one frame). Frames are converted at their native size by swscale
// (to RGB24, or straight to GRAY8 for grayscale, which is how ffmpeg's "gray" output expands
// limited-range luma to 0-255), then optionally resized with resize_bilinear.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "io/image.h"

namespace hrssm::io {

struct VideoReadOptions {
  int width = 0;   // 0 (with height 0): keep the native size
  int height = 0;
  bool grayscale = false;  // 1-channel frames instead of RGB
  Rounding rounding = Rounding::Nearest;  // of the resize
};

class VideoReader {
 public:
  // Opens the file and decodes its first frame. Throws UsageError naming the path when the file
  // is missing, is not a media file, has no video stream, or has no decodable frame.
  explicit VideoReader(const std::string& path, const VideoReadOptions& opt = {});
  ~VideoReader();
  VideoReader(const VideoReader&) = delete;
  VideoReader& operator=(const VideoReader&) = delete;

  // The next frame into `frame` (reusing its buffer); false after the last one.
  bool next(Image& frame);
  // Every remaining frame, at most max_frames of them (negative: no limit).
  std::vector<Image> read_all(int64_t max_frames = -1);

  // Frame count the container declares (or duration * rate when it declares none; 1 for a
  // still image); 0 when it cannot tell. A hint: read_all().size() is the true count.
  int64_t frame_count_hint() const;
  double fps() const;  // 0 when unknown
  int native_width() const;
  int native_height() const;
  int width() const;   // of the frames returned
  int height() const;
  int channels() const;
  const std::string& path() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Decodes a whole file (at most max_frames frames). Throws UsageError as VideoReader does.
std::vector<Image> read_video(const std::string& path, const VideoReadOptions& opt = {},
                              int64_t max_frames = -1);

// Media files directly inside dir (not recursive) with extension mp4, mkv, avi, webm, mov, png,
// jpg or jpeg (any letter case), as full paths sorted by name. Throws UsageError when dir is not
// a readable folder.
std::vector<std::string> list_media(const std::string& dir);

}  // namespace hrssm::io
