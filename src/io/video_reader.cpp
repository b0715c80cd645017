#include "io/video_reader.h"

#ifndef HRSSM_NO_MEDIA  // -DHRSSM_MEDIA=OFF defines it: no FFmpeg in this build, see #else


#include <cstring>
#include <filesystem>
#include <optional>

#include "common/error.h"
#include "io/ffmpeg_util.h"

namespace hrssm::io {

using namespace detail;

struct VideoReader::Impl {
  std::string path;
  VideoReadOptions opt;
  AVFormatContext* fmt = nullptr;
  CodecContextPtr codec;
  int stream_index = -1;
  PacketPtr packet = make_packet();
  FramePtr decoded = make_frame();
  SwsPtr sws;
  int sws_w = 0, sws_h = 0, sws_fmt = -1;  // source geometry the converter was made for
  // swscale's output, allocated by FFmpeg: its SIMD code writes whole blocks past the end of a
  // row (24 bytes after an 8x8 RGB frame, found by fuzz/fuzz_media), which an exact-size Image
  // would take as a heap overflow. FFmpeg's frames have the stride and padding it expects.
  FramePtr converted = make_frame();
  Image native;                            // converted frame at the native size
  std::optional<Image> lookahead;          // first frame, decoded by the constructor
  bool flushing = false, finished = false;

  ~Impl() { avformat_close_input(&fmt); }

  [[noreturn]] void fail(const std::string& what, int code = 0) const {
    std::string msg = "video " + path + ": " + what;
    if (code < 0) msg += " (" + av_error_text(code) + ")";
    throw UsageError(msg);
  }

  void open() {
    if (!std::filesystem::exists(path)) fail("file not found");
    if (std::filesystem::is_directory(path)) fail("is a folder, not a media file");
    AVDictionary* demux_opts = nullptr;
    av_dict_set(&demux_opts, "pattern_type", "none", 0);  // image2: '%' in a name is literal
    int r = avformat_open_input(&fmt, path.c_str(), nullptr, &demux_opts);
    av_dict_free(&demux_opts);
    if (r < 0) fail("not a readable media file", r);
    r = avformat_find_stream_info(fmt, nullptr);
    if (r < 0) fail("cannot read stream information", r);
    const AVCodec* dec = nullptr;
    stream_index = av_find_best_stream(fmt, AVMEDIA_TYPE_VIDEO, -1, -1, &dec, 0);
    if (stream_index < 0 || !dec) fail("no decodable video stream", stream_index);
    codec.reset(avcodec_alloc_context3(dec));
    r = avcodec_parameters_to_context(codec.get(), fmt->streams[stream_index]->codecpar);
    if (r < 0) fail("bad codec parameters", r);
    codec->max_pixels = kMaxImagePixels;  // frames over it fail to decode instead of allocating GBs
    r = avcodec_open2(codec.get(), dec, nullptr);
    if (r < 0) fail(std::string("cannot open decoder ") + dec->name, r);
  }

  // Feeds packets until the decoder returns a frame; false at the end of the stream.
  bool decode_one() {
    while (!finished) {
      int r = avcodec_receive_frame(codec.get(), decoded.get());
      if (r >= 0) return true;
      if (r == AVERROR_EOF) {
        finished = true;
        break;
      }
      if (r != AVERROR(EAGAIN)) fail("decoding failed", r);
      if (flushing) {  // drained without EOF: nothing more will come
        finished = true;
        break;
      }
      r = av_read_frame(fmt, packet.get());
      if (r < 0) {  // end of file (or a read error): drain the decoder
        flushing = true;
        avcodec_send_packet(codec.get(), nullptr);
        continue;
      }
      if (packet->stream_index == stream_index) {
        r = avcodec_send_packet(codec.get(), packet.get());
        // A corrupt packet is skipped, as ffmpeg and OpenCV do; the decoder resynchronises.
        (void)r;
      }
      av_packet_unref(packet.get());
    }
    return false;
  }

  void convert(Image& out) {
    const AVFrame* f = decoded.get();
    const AVPixelFormat dst_fmt = opt.grayscale ? AV_PIX_FMT_GRAY8 : AV_PIX_FMT_RGB24;
    if (!sws || f->width != sws_w || f->height != sws_h || f->format != sws_fmt) {
      // Same-size conversion; SWS_BICUBIC is what OpenCV's FFmpeg backend uses for chroma.
      sws.reset(sws_getContext(f->width, f->height, static_cast<AVPixelFormat>(f->format),
                               f->width, f->height, dst_fmt, SWS_BICUBIC, nullptr, nullptr,
                               nullptr));
      if (!sws) fail("cannot convert pixel format");
      sws_w = f->width;
      sws_h = f->height;
      sws_fmt = f->format;
      allocate_converted(f->width, f->height, dst_fmt);
    }
    const int channels = opt.grayscale ? 1 : 3;
    Image& target = resizing(f->width, f->height) ? native : out;
    if (target.width != f->width || target.height != f->height || target.channels != channels) {
      target = Image(f->width, f->height, channels);
    }
    sws_scale(sws.get(), f->data, f->linesize, 0, f->height, converted->data, converted->linesize);
    const size_t row = size_t(f->width) * channels;
    for (int y = 0; y < f->height; ++y)
      std::memcpy(target.data.data() + y * row, converted->data[0] + size_t(y) * converted->linesize[0], row);
    if (&target == &native) out = resize_bilinear(native, opt.width, opt.height, opt.rounding);
  }

  void allocate_converted(int w, int h, AVPixelFormat fmt) {
    av_frame_unref(converted.get());
    converted->width = w;
    converted->height = h;
    converted->format = fmt;
    const int r = av_frame_get_buffer(converted.get(), 0);
    if (r < 0) fail("cannot allocate a frame", r);
  }

  bool resizing(int w, int h) const {
    return opt.width > 0 && opt.height > 0 && (w != opt.width || h != opt.height);
  }

  bool next(Image& out) {
    if (lookahead) {
      out = std::move(*lookahead);
      lookahead.reset();
      return true;
    }
    if (!decode_one()) return false;
    convert(out);
    av_frame_unref(decoded.get());
    return true;
  }
};

VideoReader::VideoReader(const std::string& path, const VideoReadOptions& opt)
    : impl_(std::make_unique<Impl>()) {
  init_ffmpeg_logging();
  if ((opt.width > 0) != (opt.height > 0) || opt.width < 0 || opt.height < 0) {
    throw UsageError("video " + path + ": resize needs both width and height > 0 (or neither)");
  }
  impl_->path = path;
  impl_->opt = opt;
  impl_->open();
  Image first;
  if (!impl_->next(first)) impl_->fail("contains no decodable frame");
  impl_->lookahead = std::move(first);
}

VideoReader::~VideoReader() = default;

bool VideoReader::next(Image& frame) { return impl_->next(frame); }

std::vector<Image> VideoReader::read_all(int64_t max_frames) {
  std::vector<Image> frames;
  Image f;
  while ((max_frames < 0 || int64_t(frames.size()) < max_frames) && next(f)) {
    frames.push_back(std::move(f));
    f = Image();
  }
  return frames;
}

int64_t VideoReader::frame_count_hint() const {
  const AVStream* s = impl_->fmt->streams[impl_->stream_index];
  if (s->nb_frames > 0) return s->nb_frames;
  // A still image (image2 demuxer, or a *_pipe one such as png_pipe): one file, one frame.
  const char* demuxer = impl_->fmt->iformat->name;
  if (std::strstr(demuxer, "image2") || std::strstr(demuxer, "_pipe")) return 1;
  const double rate = fps();
  if (s->duration > 0 && rate > 0) return int64_t(s->duration * av_q2d(s->time_base) * rate + 0.5);
  if (impl_->fmt->duration > 0 && rate > 0) {
    return int64_t(double(impl_->fmt->duration) / AV_TIME_BASE * rate + 0.5);
  }
  return 0;
}

double VideoReader::fps() const {
  const AVStream* s = impl_->fmt->streams[impl_->stream_index];
  const AVRational r = s->avg_frame_rate.num > 0 ? s->avg_frame_rate : s->r_frame_rate;
  return r.num > 0 && r.den > 0 ? av_q2d(r) : 0.0;
}

int VideoReader::native_width() const { return impl_->codec->width; }
int VideoReader::native_height() const { return impl_->codec->height; }
int VideoReader::width() const { return impl_->opt.width > 0 ? impl_->opt.width : native_width(); }
int VideoReader::height() const {
  return impl_->opt.height > 0 ? impl_->opt.height : native_height();
}
int VideoReader::channels() const { return impl_->opt.grayscale ? 1 : 3; }
const std::string& VideoReader::path() const { return impl_->path; }

std::vector<Image> read_video(const std::string& path, const VideoReadOptions& opt,
                              int64_t max_frames) {
  return VideoReader(path, opt).read_all(max_frames);
}

}  // namespace hrssm::io

#else  // HRSSM_NO_MEDIA: a build without FFmpeg (-DHRSSM_MEDIA=OFF); every reader refuses to open.

#include "common/error.h"

namespace hrssm::io {

struct VideoReader::Impl {
  std::string path;
};

VideoReader::VideoReader(const std::string& path, const VideoReadOptions&) {
  throw UsageError("cannot read media file " + path +
                   ": this build has no video support (built with -DHRSSM_MEDIA=OFF)");
}
VideoReader::~VideoReader() = default;
bool VideoReader::next(Image&) { return false; }
std::vector<Image> VideoReader::read_all(int64_t) { return {}; }
int64_t VideoReader::frame_count_hint() const { return 0; }
double VideoReader::fps() const { return 0.0; }
int VideoReader::native_width() const { return 0; }
int VideoReader::native_height() const { return 0; }
int VideoReader::width() const { return 0; }
int VideoReader::height() const { return 0; }
int VideoReader::channels() const { return 0; }
const std::string& VideoReader::path() const { return impl_->path; }

std::vector<Image> read_video(const std::string& path, const VideoReadOptions& opt,
                              int64_t max_frames) {
  return VideoReader(path, opt).read_all(max_frames);
}

}  // namespace hrssm::io

#endif  // HRSSM_NO_MEDIA
