// Videos and images through FFmpeg (io::VideoReader: distraction clips and stills).
//
// Byte 0 picks the file extension (FFmpeg's demuxer choice leans on it) and the read options
// (grayscale, resize), the rest is the file. At most a few frames are decoded so that each input
// stays fast. FFmpeg itself is not instrumented: this checks our use of it (limits, error paths,
// pixel conversion, resize, the frame buffers we hand to swscale).
#include "common/error.h"
#include "fuzz_util.h"
#include "io/ffmpeg_util.h"
#include "io/video_reader.h"

namespace {

const char* const kExtensions[] = {"mp4", "mkv", "avi", "webm", "mov", "png", "jpg", "gif"};

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  hrssm::io::detail::init_ffmpeg_logging();
  av_log_set_level(AV_LOG_QUIET);  // corrupt input is the point; its log lines only slow the run
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  const uint8_t mode = data[0];
  const std::string ext = kExtensions[mode % 8];
  hrssm::io::VideoReadOptions opt;
  opt.grayscale = (mode & 0x08) != 0;
  if (mode & 0x10) opt.width = opt.height = 7;  // an odd size: exercises resize_bilinear
  const std::string path = hrssm::fuzz::write_scratch(data + 1, size - 1, "input." + ext);
  try {
    hrssm::io::VideoReader reader(path, opt);
    (void)reader.frame_count_hint();
    (void)reader.fps();
    (void)reader.read_all(3);
  } catch (const hrssm::UsageError&) {
  }
  return 0;
}
