#include "distract/procedural_source.h"

#include <algorithm>
#include <cmath>
#include <memory>

#include "common/error.h"
#include "common/rng.h"

namespace hrssm::distract {

namespace {

constexpr int kWaves = 3;
constexpr int kShapes = 4;

// A separable wave: sin(fx*x + wx*t + px) * cos(fy*y + wy*t + py), weighted per channel.
struct Wave {
  double fx, fy, wx, wy, px, py;
  double weight[3];
};

// A disc or rectangle moving on a straight line that bounces off the image border.
struct Shape {
  bool disc;
  double x0, y0, vx, vy, half_w, half_h;
  double stripe_freq, stripe_dir;
  double rgb[3];
};

// Position on a bouncing path in [lo, hi] at time t (a triangle wave).
double bounce(double start, double velocity, double t, double lo, double hi) {
  const double span = hi - lo;
  double u = std::fmod((start - lo) + velocity * t, 2.0 * span);
  if (u < 0) u += 2.0 * span;
  return lo + (u <= span ? u : 2.0 * span - u);
}

struct Scene {
  Wave waves[kWaves];
  Shape shapes[kShapes];

  explicit Scene(Rng& rng) {
    for (auto& w : waves) {
      w.fx = rng.uniform(2.0, 12.0);
      w.fy = rng.uniform(2.0, 12.0);
      w.wx = rng.uniform(-0.08, 0.08);
      w.wy = rng.uniform(-0.08, 0.08);
      w.px = rng.uniform(0, 2 * M_PI);
      w.py = rng.uniform(0, 2 * M_PI);
      for (double& c : w.weight) c = rng.uniform(-0.5, 0.5);
    }
    for (auto& s : shapes) {
      s.disc = rng.uniform() < 0.5;
      s.x0 = rng.uniform();
      s.y0 = rng.uniform();
      s.vx = rng.uniform(-0.015, 0.015);
      s.vy = rng.uniform(-0.015, 0.015);
      s.half_w = rng.uniform(0.06, 0.2);
      s.half_h = s.disc ? s.half_w : rng.uniform(0.06, 0.2);
      s.stripe_freq = rng.uniform(10.0, 40.0);
      s.stripe_dir = rng.uniform(0, M_PI);
      for (double& c : s.rgb) c = rng.uniform();
    }
  }

  // Renders frame t (frame index) as RGB at w x h into out (w*h*3).
  void render(int t, int w, int h, uint8_t* out) const {
    std::vector<double> row(kWaves * w), col(kWaves * h);
    for (int k = 0; k < kWaves; ++k) {
      const Wave& v = waves[k];
      for (int x = 0; x < w; ++x) row[k * w + x] = std::sin(v.fx * (x + 0.5) / w + v.wx * t + v.px);
      for (int y = 0; y < h; ++y) col[k * h + y] = std::cos(v.fy * (y + 0.5) / h + v.wy * t + v.py);
    }
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        uint8_t* px = out + 3 * (static_cast<size_t>(y) * w + x);
        for (int c = 0; c < 3; ++c) {
          double val = 0.5;
          for (int k = 0; k < kWaves; ++k) val += waves[k].weight[c] * row[k * w + x] * col[k * h + y];
          px[c] = static_cast<uint8_t>(std::clamp(val, 0.0, 1.0) * 255.0);
        }
      }
    for (const Shape& s : shapes) draw_shape(s, t, w, h, out);
  }

  static void draw_shape(const Shape& s, int t, int w, int h, uint8_t* out) {
    const double cx = bounce(s.x0, s.vx, t, s.half_w, 1.0 - s.half_w);
    const double cy = bounce(s.y0, s.vy, t, s.half_h, 1.0 - s.half_h);
    const double dx = std::cos(s.stripe_dir), dy = std::sin(s.stripe_dir);
    const int x0 = std::max(0, static_cast<int>((cx - s.half_w) * w));
    const int x1 = std::min(w - 1, static_cast<int>((cx + s.half_w) * w));
    const int y0 = std::max(0, static_cast<int>((cy - s.half_h) * h));
    const int y1 = std::min(h - 1, static_cast<int>((cy + s.half_h) * h));
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) {
        const double u = ((x + 0.5) / w - cx) / s.half_w, v = ((y + 0.5) / h - cy) / s.half_h;
        if (s.disc ? u * u + v * v > 1.0 : std::abs(u) > 1.0 || std::abs(v) > 1.0) continue;
        const double stripe = std::sin(s.stripe_freq * ((x + 0.5) / w * dx + (y + 0.5) / h * dy)) > 0 ? 1.0 : 0.45;
        uint8_t* px = out + 3 * (static_cast<size_t>(y) * w + x);
        for (int c = 0; c < 3; ++c) px[c] = static_cast<uint8_t>(s.rgb[c] * stripe * 255.0);
      }
  }
};

// ITU-R BT.601 luma, as FFmpeg's "gray" pixel format.
void to_gray(const uint8_t* rgb, int n, uint8_t* gray) {
  for (int i = 0; i < n; ++i)
    gray[i] = static_cast<uint8_t>(
        std::lround(0.299 * rgb[3 * i] + 0.587 * rgb[3 * i + 1] + 0.114 * rgb[3 * i + 2]));
}

}  // namespace

ProceduralSource::ProceduralSource(uint64_t variant, int num_clips, int frames_per_clip)
    : variant_(variant), num_clips_(num_clips), frames_per_clip_(frames_per_clip) {}

std::string ProceduralSource::name(int i) const {
  return "procedural:" + std::to_string(variant_) + "#" + std::to_string(i);
}

std::string ProceduralSource::key() const {
  return "procedural:" + std::to_string(variant_) + "/" + std::to_string(num_clips_) + "x" +
         std::to_string(frames_per_clip_);
}

ClipPtr ProceduralSource::load(int i, const FrameFormat& fmt) const {
  Rng rng = Rng(mix64(variant_ ^ 0x70726f63ULL)).fork("clip", static_cast<uint64_t>(i));
  const Scene scene(rng);
  auto clip = std::make_shared<Clip>();
  clip->width = fmt.width;
  clip->height = fmt.height;
  clip->channels = fmt.gray ? 1 : 3;
  const int n = fmt.max_frames > 0 ? std::min(fmt.max_frames, frames_per_clip_) : frames_per_clip_;
  const int pixels = fmt.width * fmt.height;
  std::vector<uint8_t> rgb(static_cast<size_t>(pixels) * 3);
  clip->frames.resize(n);
  for (int t = 0; t < n; ++t) {
    scene.render(t, fmt.width, fmt.height, rgb.data());
    if (fmt.gray) {
      clip->frames[t].resize(pixels);
      to_gray(rgb.data(), pixels, clip->frames[t].data());
    } else {
      clip->frames[t] = rgb;
    }
  }
  return clip;
}

bool ProceduralSource::parse(const std::string& source, uint64_t& variant) {
  if (source.empty() || source == "procedural") {
    variant = 0;
    return true;
  }
  const std::string prefix = "procedural:";
  if (source.rfind(prefix, 0) != 0) return false;
  const std::string k = source.substr(prefix.size());
  if (k.empty() || k.find_first_not_of("0123456789") != std::string::npos)
    throw UsageError("bad procedural source '" + source + "'; expected procedural or procedural:<number>");
  variant = std::stoull(k);
  return true;
}

}  // namespace hrssm::distract
