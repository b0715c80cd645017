// Writing RGB frames to a video file (io layer).
//
// H.264 (libx264 through libavcodec, CRF 18, preset veryfast) when the FFmpeg build has it, else
// MPEG-4 part 2 at a fixed high quality; yuv420p; the container follows the file extension (mp4
// when it names none FFmpeg knows). yuv420p needs even width and height.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

namespace hrssm::io {

class VideoWriter {
 public:
  // Throws UsageError naming the path when it cannot be written, or for odd/non-positive sizes
  // or a non-positive fps.
  VideoWriter(const std::string& path, int width, int height, double fps);
  ~VideoWriter();  // closes (errors on close are swallowed: call close() to see them)
  VideoWriter(const VideoWriter&) = delete;
  VideoWriter& operator=(const VideoWriter&) = delete;

  // One frame of height*width*3 bytes, RGB, row 0 = top.
  void write(const uint8_t* rgb);
  // Flushes the encoder and finishes the file. Idempotent.
  void close();

  int frames_written() const;
  // "libx264" or "mpeg4".
  std::string codec_name() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace hrssm::io
