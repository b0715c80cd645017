#include "io/video_writer.h"

#ifndef HRSSM_NO_MEDIA  // -DHRSSM_MEDIA=OFF defines it: no FFmpeg in this build, see #else


#include <cmath>
#include <cstdio>
#include <cstring>
#include <exception>
#include <stdexcept>

#include "common/atomic_file.h"
#include "common/error.h"
#include "io/ffmpeg_util.h"

extern "C" {
#include <libavutil/opt.h>
#include <libavutil/pixdesc.h>
}

namespace hrssm::io {

using namespace detail;

namespace {

bool container_takes(const AVOutputFormat* of, AVCodecID id) {
  return avformat_query_codec(of, id, FF_COMPLIANCE_NORMAL) == 1;
}

// libx264, else MPEG-4 part 2, where the container takes them (mp4, mkv, avi, mov); otherwise
// the container's own default (webm: VP9/VP8, jpg: MJPEG, png: PNG through the image2 muxer).
const AVCodec* pick_encoder(const AVOutputFormat* of, const std::string& path) {
  if (std::strcmp(of->name, "image2") == 0) {  // its codec comes from the file extension
    return avcodec_find_encoder(
        av_guess_codec(of, nullptr, path.c_str(), nullptr, AVMEDIA_TYPE_VIDEO));
  }
  if (container_takes(of, AV_CODEC_ID_H264)) {
    if (const AVCodec* c = avcodec_find_encoder_by_name("libx264")) return c;
  }
  if (container_takes(of, AV_CODEC_ID_MPEG4)) {
    if (const AVCodec* c = avcodec_find_encoder(AV_CODEC_ID_MPEG4)) return c;
  }
  return of->video_codec != AV_CODEC_ID_NONE ? avcodec_find_encoder(of->video_codec) : nullptr;
}

// yuv420p where the encoder takes it (MJPEG wants its full-range twin), else its first format.
AVPixelFormat pick_pixel_format(const AVCodec* enc) {
  if (enc->id == AV_CODEC_ID_MJPEG) return AV_PIX_FMT_YUVJ420P;
  if (!enc->pix_fmts) return AV_PIX_FMT_YUV420P;
  for (const AVPixelFormat* p = enc->pix_fmts; *p != AV_PIX_FMT_NONE; ++p) {
    if (*p == AV_PIX_FMT_YUV420P) return *p;
  }
  return enc->pix_fmts[0];
}

// High, constant quality: the videos are small and are read back for training or inspection.
void set_quality(AVCodecContext* c, const AVCodec* enc) {
  switch (enc->id) {
    case AV_CODEC_ID_H264:
      av_opt_set(c->priv_data, "preset", "veryfast", 0);
      av_opt_set(c->priv_data, "crf", "18", 0);
      break;
    case AV_CODEC_ID_VP8:
    case AV_CODEC_ID_VP9:
      c->bit_rate = 4000000;  // libvpx's crf is capped by the bit rate
      av_opt_set(c->priv_data, "crf", "10", 0);
      av_opt_set(c->priv_data, "deadline", "realtime", 0);
      av_opt_set(c->priv_data, "cpu-used", "8", 0);
      break;
    default:
      c->flags |= AV_CODEC_FLAG_QSCALE;
      c->global_quality = FF_QP2LAMBDA * 2;
  }
}

// Integer frame rate when fps is one (exact timestamps), else a millisecond-precise rational.
AVRational fps_rational(double fps) {
  const int rounded = static_cast<int>(fps + 0.5);
  if (std::abs(fps - rounded) < 1e-9) return AVRational{rounded, 1};
  return AVRational{static_cast<int>(fps * 1000 + 0.5), 1000};
}

}  // namespace

struct VideoWriter::Impl {
  std::string path;
  std::string temp;  // what FFmpeg writes; renamed to `path` by close() (common/atomic_file.h)
  int uncaught_at_open = std::uncaught_exceptions();
  int width, height;
  AVFormatContext* fmt = nullptr;
  CodecContextPtr codec;
  AVStream* stream = nullptr;
  const AVCodec* encoder = nullptr;
  AVPixelFormat pix_fmt = AV_PIX_FMT_YUV420P;
  FramePtr yuv;  // the frame in the encoder's pixel format
  PacketPtr packet = make_packet();
  SwsPtr sws;
  int64_t next_pts = 0;
  bool open = false;

  [[noreturn]] void fail(const std::string& what, int code) const {
    const std::string message = "video " + path + ": " + what + " (" + av_error_text(code) + ")";
    if (code < 0 && is_io_failure(AVUNERROR(code))) throw IoError(message);  // disk full mid-video
    throw UsageError(message);
  }

  void open_container() {
    // The temporary keeps the extension, by which FFmpeg picks the container.
    int r = avformat_alloc_output_context2(&fmt, nullptr, nullptr, temp.c_str());
    if (r < 0 || !fmt) r = avformat_alloc_output_context2(&fmt, nullptr, "mp4", temp.c_str());
    if (r < 0 || !fmt) fail("cannot choose a container", r);
  }

  void choose_encoder() {
    encoder = pick_encoder(fmt->oformat, path);
    if (!encoder) {
      throw UsageError("video " + path + ": no video encoder for container " +
                       fmt->oformat->name);
    }
    pix_fmt = pick_pixel_format(encoder);
    const AVPixFmtDescriptor* desc = av_pix_fmt_desc_get(pix_fmt);
    const bool subsampled = desc && (desc->log2_chroma_w || desc->log2_chroma_h);
    if (subsampled && (width % 2 || height % 2)) {
      throw UsageError("video " + path + ": size " + std::to_string(width) + "x" +
                       std::to_string(height) + " must be even for " + av_get_pix_fmt_name(pix_fmt));
    }
  }

  void open_encoder(double fps) {
    const AVCodec* enc = encoder;
    codec.reset(avcodec_alloc_context3(enc));
    AVCodecContext* c = codec.get();
    c->width = width;
    c->height = height;
    c->pix_fmt = pix_fmt;
    c->framerate = fps_rational(fps);
    c->time_base = av_inv_q(c->framerate);
    c->gop_size = 12;
    if (fmt->oformat->flags & AVFMT_GLOBALHEADER) c->flags |= AV_CODEC_FLAG_GLOBAL_HEADER;
    set_quality(c, enc);
    int r = avcodec_open2(c, enc, nullptr);
    if (r < 0) fail(std::string("cannot open encoder ") + enc->name, r);
    stream = avformat_new_stream(fmt, nullptr);
    if (!stream) throw std::bad_alloc();
    stream->time_base = c->time_base;
    stream->avg_frame_rate = c->framerate;
    r = avcodec_parameters_from_context(stream->codecpar, c);
    if (r < 0) fail("cannot set stream parameters", r);
  }

  void open_file() {
    if (!(fmt->oformat->flags & AVFMT_NOFILE)) {
      int r = avio_open(&fmt->pb, temp.c_str(), AVIO_FLAG_WRITE);
      if (r < 0) fail("cannot open for writing", r);
    }
    AVDictionary* mux_opts = nullptr;
    av_dict_set(&mux_opts, "update", "1", 0);  // image2: one file name, rewritten per frame
    int r = avformat_write_header(fmt, &mux_opts);
    av_dict_free(&mux_opts);
    if (r < 0) fail("cannot write the header", r);
  }

  void make_frame_buffers() {
    yuv = make_frame();
    yuv->format = pix_fmt;
    yuv->width = width;
    yuv->height = height;
    if (av_frame_get_buffer(yuv.get(), 0) < 0) throw std::bad_alloc();
    sws.reset(sws_getContext(width, height, AV_PIX_FMT_RGB24, width, height, pix_fmt,
                             SWS_BILINEAR, nullptr, nullptr, nullptr));
    if (!sws) throw std::runtime_error("video " + path + ": cannot create the RGB converter");
  }

  // Sends `frame` (null = flush) and writes every packet the encoder gives back.
  void encode(AVFrame* frame) {
    int r = avcodec_send_frame(codec.get(), frame);
    if (r < 0) fail("encoder refused a frame", r);
    while ((r = avcodec_receive_packet(codec.get(), packet.get())) >= 0) {
      av_packet_rescale_ts(packet.get(), codec->time_base, stream->time_base);
      packet->stream_index = stream->index;
      r = av_interleaved_write_frame(fmt, packet.get());
      if (r < 0) fail("cannot write a packet", r);
    }
    if (r != AVERROR(EAGAIN) && r != AVERROR_EOF) fail("encoding failed", r);
  }

  // Closes FFmpeg's file; returns avio_closep's result (a failed final flush: disk full).
  int release() {
    int r = 0;
    if (fmt) {
      if (fmt->pb && !(fmt->oformat->flags & AVFMT_NOFILE)) r = avio_closep(&fmt->pb);
      avformat_free_context(fmt);
      fmt = nullptr;
    }
    return r;
  }

  // After a failure: nothing appears under `path`.
  void discard() {
    release();
    std::remove(temp.c_str());
  }
};

VideoWriter::VideoWriter(const std::string& path, int width, int height, double fps)
    : impl_(std::make_unique<Impl>()) {
  init_ffmpeg_logging();
  if (width <= 0 || height <= 0) {
    throw UsageError("video " + path + ": size " + std::to_string(width) + "x" +
                     std::to_string(height) + " must be positive");
  }
  if (!(fps > 0)) throw UsageError("video " + path + ": fps must be positive");
  Impl& s = *impl_;
  s.path = path;
  s.temp = temp_path_for(path);
  s.width = width;
  s.height = height;
  try {
    s.open_container();
    s.choose_encoder();
    s.open_encoder(fps);
    s.open_file();
    s.make_frame_buffers();
  } catch (...) {
    s.discard();
    throw;
  }
  s.open = true;
}

VideoWriter::~VideoWriter() {
  // Destroyed while an error propagates: the video was abandoned, so nothing appears under its
  // name. Otherwise the file is finished (close() reports errors to callers that want them).
  if (std::uncaught_exceptions() <= impl_->uncaught_at_open) {
    try {
      close();
    } catch (...) {
      // Destructors must not throw.
    }
  }
  impl_->discard();  // a no-op after a successful close
}

void VideoWriter::write(const uint8_t* rgb) {
  Impl& s = *impl_;
  if (!s.open) throw UsageError("video " + s.path + ": write after close");
  if (av_frame_make_writable(s.yuv.get()) < 0) throw std::bad_alloc();
  const uint8_t* src[1] = {rgb};
  const int stride[1] = {3 * s.width};
  sws_scale(s.sws.get(), src, stride, 0, s.height, s.yuv->data, s.yuv->linesize);
  s.yuv->pts = s.next_pts++;
  s.encode(s.yuv.get());
}

void VideoWriter::close() {
  Impl& s = *impl_;
  if (!s.open) return;
  s.open = false;
  try {
    s.encode(nullptr);
    int r = av_write_trailer(s.fmt);
    if (r < 0) s.fail("cannot write the trailer", r);
    r = s.release();
    if (r < 0) s.fail("cannot finish the file", r);
    commit_temp_file(s.temp, s.path);
  } catch (...) {
    s.discard();
    throw;
  }
}

int VideoWriter::frames_written() const { return static_cast<int>(impl_->next_pts); }

std::string VideoWriter::codec_name() const {
  return impl_->codec ? impl_->codec->codec->name : "";
}

}  // namespace hrssm::io

#else  // HRSSM_NO_MEDIA: a build without FFmpeg (-DHRSSM_MEDIA=OFF); every writer refuses to start.

#include "common/error.h"

namespace hrssm::io {

struct VideoWriter::Impl {};

VideoWriter::VideoWriter(const std::string& path, int, int, double) {
  throw UsageError("cannot write video " + path +
                   ": this build has no video support (built with -DHRSSM_MEDIA=OFF)");
}
VideoWriter::~VideoWriter() = default;
void VideoWriter::write(const uint8_t*) {}
void VideoWriter::close() {}
int VideoWriter::frames_written() const { return 0; }
std::string VideoWriter::codec_name() const { return {}; }

}  // namespace hrssm::io

#endif  // HRSSM_NO_MEDIA
