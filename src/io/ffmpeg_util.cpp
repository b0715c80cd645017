// Compiled only with FFmpeg (HRSSM_NO_MEDIA, from -DHRSSM_MEDIA=OFF, leaves this file empty).
#ifndef HRSSM_NO_MEDIA

#include "io/ffmpeg_util.h"

#include <mutex>
#include <new>

namespace hrssm::io::detail {

std::string av_error_text(int code) {
  char buf[AV_ERROR_MAX_STRING_SIZE] = {};
  av_strerror(code, buf, sizeof(buf));
  return buf;
}

void init_ffmpeg_logging() {
  static std::once_flag once;
  std::call_once(once, [] { av_log_set_level(AV_LOG_ERROR); });
}

FramePtr make_frame() {
  AVFrame* f = av_frame_alloc();
  if (!f) throw std::bad_alloc();
  return FramePtr(f);
}

PacketPtr make_packet() {
  AVPacket* p = av_packet_alloc();
  if (!p) throw std::bad_alloc();
  return PacketPtr(p);
}

}  // namespace hrssm::io::detail

#endif  // HRSSM_NO_MEDIA
