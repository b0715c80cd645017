#include "io/video_writer.h"

#include <cmath>
#include <stdexcept>

#include "common/error.h"
#include "io/ffmpeg_util.h"

extern "C" {
#include <libavutil/opt.h>
}

namespace hrssm::io {

using namespace detail;

namespace {

const AVCodec* pick_encoder() {
  if (const AVCodec* c = avcodec_find_encoder_by_name("libx264")) return c;
  return avcodec_find_encoder(AV_CODEC_ID_MPEG4);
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
  int width, height;
  AVFormatContext* fmt = nullptr;
  CodecContextPtr codec;
  AVStream* stream = nullptr;
  FramePtr yuv;
  PacketPtr packet = make_packet();
  SwsPtr sws;
  int64_t next_pts = 0;
  bool open = false;

  [[noreturn]] void fail(const std::string& what, int code) const {
    throw UsageError("video " + path + ": " + what + " (" + av_error_text(code) + ")");
  }

  void open_container() {
    int r = avformat_alloc_output_context2(&fmt, nullptr, nullptr, path.c_str());
    if (r < 0 || !fmt) r = avformat_alloc_output_context2(&fmt, nullptr, "mp4", path.c_str());
    if (r < 0 || !fmt) fail("cannot choose a container", r);
  }

  void open_encoder(double fps) {
    const AVCodec* enc = pick_encoder();
    if (!enc) throw UsageError("video " + path + ": FFmpeg has neither libx264 nor mpeg4");
    codec.reset(avcodec_alloc_context3(enc));
    AVCodecContext* c = codec.get();
    c->width = width;
    c->height = height;
    c->pix_fmt = AV_PIX_FMT_YUV420P;
    c->framerate = fps_rational(fps);
    c->time_base = av_inv_q(c->framerate);
    c->gop_size = 12;
    if (fmt->oformat->flags & AVFMT_GLOBALHEADER) c->flags |= AV_CODEC_FLAG_GLOBAL_HEADER;
    if (enc->id == AV_CODEC_ID_H264) {
      av_opt_set(c->priv_data, "preset", "veryfast", 0);
      av_opt_set(c->priv_data, "crf", "18", 0);
    } else {
      c->flags |= AV_CODEC_FLAG_QSCALE;
      c->global_quality = FF_QP2LAMBDA * 2;
    }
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
      int r = avio_open(&fmt->pb, path.c_str(), AVIO_FLAG_WRITE);
      if (r < 0) fail("cannot open for writing", r);
    }
    int r = avformat_write_header(fmt, nullptr);
    if (r < 0) fail("cannot write the header", r);
  }

  void make_frame_buffers() {
    yuv = make_frame();
    yuv->format = AV_PIX_FMT_YUV420P;
    yuv->width = width;
    yuv->height = height;
    if (av_frame_get_buffer(yuv.get(), 0) < 0) throw std::bad_alloc();
    sws.reset(sws_getContext(width, height, AV_PIX_FMT_RGB24, width, height, AV_PIX_FMT_YUV420P,
                             SWS_BILINEAR, nullptr, nullptr, nullptr));
    if (!sws) throw std::runtime_error("video " + path + ": cannot create the RGB->YUV converter");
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

  void release() {
    if (fmt) {
      if (fmt->pb && !(fmt->oformat->flags & AVFMT_NOFILE)) avio_closep(&fmt->pb);
      avformat_free_context(fmt);
      fmt = nullptr;
    }
  }
};

VideoWriter::VideoWriter(const std::string& path, int width, int height, double fps)
    : impl_(std::make_unique<Impl>()) {
  init_ffmpeg_logging();
  if (width <= 0 || height <= 0 || width % 2 || height % 2) {
    throw UsageError("video " + path + ": size " + std::to_string(width) + "x" +
                     std::to_string(height) + " must be positive and even (yuv420p)");
  }
  if (!(fps > 0)) throw UsageError("video " + path + ": fps must be positive");
  Impl& s = *impl_;
  s.path = path;
  s.width = width;
  s.height = height;
  try {
    s.open_container();
    s.open_encoder(fps);
    s.open_file();
    s.make_frame_buffers();
  } catch (...) {
    s.release();
    throw;
  }
  s.open = true;
}

VideoWriter::~VideoWriter() {
  try {
    close();
  } catch (...) {
    // Destructors must not throw; close() reports errors to callers that want them.
  }
  impl_->release();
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
  s.encode(nullptr);
  const int r = av_write_trailer(s.fmt);
  if (r < 0) s.fail("cannot write the trailer", r);
  s.release();
}

int VideoWriter::frames_written() const { return static_cast<int>(impl_->next_pts); }

std::string VideoWriter::codec_name() const {
  return impl_->codec ? impl_->codec->codec->name : "";
}

}  // namespace hrssm::io
