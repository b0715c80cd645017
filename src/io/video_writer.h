// Writing RGB frames to a video file (io layer).
//
// The container follows the file extension (mp4 when it names none FFmpeg knows). Codec: H.264
// (libx264 through libavcodec, CRF 18, preset veryfast) when the FFmpeg build has it, else
// MPEG-4 part 2 at a fixed high quality, in yuv420p (which needs even width and height); for
// containers that take neither, the container's default: webm VP9/VP8, and single .jpg/.png
// images through the image2 muxer (each write replaces the image).
#pragma once

#include <cstdint>
#include <memory>
#include <string>

namespace hrssm::io {

class VideoWriter {
 public:
  // Throws UsageError naming the path when it cannot be written, for non-positive sizes (odd
  // ones with a chroma-subsampled format) or a non-positive fps.
  VideoWriter(const std::string& path, int width, int height, double fps);
  // The file is written under a hidden temporary name and appears under `path` only when it is
  // complete (close()), so a killed process never leaves a torn video there.
  // Closes (errors on close are swallowed: call close() to see them), except while an exception
  // propagates: then the unfinished video is discarded.
  ~VideoWriter();
  VideoWriter(const VideoWriter&) = delete;
  VideoWriter& operator=(const VideoWriter&) = delete;

  // One frame of height*width*3 bytes, RGB, row 0 = top.
  void write(const uint8_t* rgb);
  // Flushes the encoder and finishes the file. Idempotent.
  void close();

  int frames_written() const;
  // The encoder's FFmpeg name: "libx264", "mpeg4", "libvpx-vp9", "mjpeg", "png", ...
  std::string codec_name() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace hrssm::io
