#include "distract/keying.h"

#include <algorithm>
#include <stdexcept>

#include "common/error.h"

namespace hrssm::distract {

KeyRule parse_key_rule(const std::string& name) {
  if (name == "segmentation" || name == "seg") return KeyRule::Segmentation;
  if (name == "blue") return KeyRule::Blue;
  if (name == "green") return KeyRule::Green;
  throw UsageError("unknown background key '" + name + "'; expected segmentation, blue or green");
}

void rgb_to_hsv(uint8_t r, uint8_t g, uint8_t b, double& h, double& s, double& v) {
  const int mx = std::max({r, g, b});
  const int mn = std::min({r, g, b});
  const double d = mx - mn;
  v = mx;
  s = mx == 0 ? 0.0 : 255.0 * d / mx;
  if (d == 0) {
    h = 0.0;
  } else if (mx == r) {
    h = 60.0 * (g - b) / d;
    if (h < 0) h += 360.0;
  } else if (mx == g) {
    h = 60.0 * (b - r) / d + 120.0;
  } else {
    h = 60.0 * (r - g) / d + 240.0;
  }
}

bool green_key(uint8_t r, uint8_t g, uint8_t b) {
  double h, s, v;
  rgb_to_hsv(r, g, b, h, s, v);
  return h >= 100.0 && h <= 185.0 && s >= 80.0 && v >= 70.0;
}

std::vector<uint8_t> floor_geoms(const mjModel* m) {
  const int grid = mj_name2id(m, mjOBJ_MATERIAL, "grid");
  std::vector<uint8_t> floor(m->ngeom, 0);
  for (int g = 0; g < m->ngeom; ++g)
    floor[g] = m->geom_type[g] == mjGEOM_PLANE && (grid < 0 || m->geom_matid[g] == grid);
  return floor;
}

void BackgroundKey::bind(const mjModel* m) {
  if (m == bound_) return;
  bound_ = m;
  background_geom_ = floor_ ? floor_geoms(m) : std::vector<uint8_t>(m->ngeom, 0);
}

void BackgroundKey::mask(const uint8_t* rgb, const int32_t* seg, int n, std::vector<uint8_t>& out) const {
  out.resize(n);
  switch (rule_) {
    case KeyRule::Blue:
      for (int i = 0; i < n; ++i) out[i] = blue_key(rgb[3 * i], rgb[3 * i + 1], rgb[3 * i + 2]);
      return;
    case KeyRule::Green:
      for (int i = 0; i < n; ++i) out[i] = green_key(rgb[3 * i], rgb[3 * i + 1], rgb[3 * i + 2]);
      return;
    case KeyRule::Segmentation: {
      if (!seg) throw std::logic_error("segmentation key without a segmentation render");
      const int ng = static_cast<int>(background_geom_.size());
      // -1 is the skybox; other negative codes (sites, tendons) are never background.
      for (int i = 0; i < n; ++i) {
        const int id = seg[i];
        out[i] = id == -1 || (id >= 0 && id < ng && background_geom_[id]);
      }
      return;
    }
  }
}

void replace_background(uint8_t* rgb, const uint8_t* mask, const uint8_t* frame, int channels, int n) {
  if (channels == 1) {
    for (int i = 0; i < n; ++i)
      if (mask[i]) rgb[3 * i] = rgb[3 * i + 1] = rgb[3 * i + 2] = frame[i];
  } else {
    for (int i = 0; i < n; ++i)
      if (mask[i]) {
        rgb[3 * i] = frame[3 * i];
        rgb[3 * i + 1] = frame[3 * i + 1];
        rgb[3 * i + 2] = frame[3 * i + 2];
      }
  }
}

}  // namespace hrssm::distract
