// Background keys: which pixels of a rendered frame are background (and get replaced).
//
// Three rules:
//  - Blue (the natural-video reference, docs/tasks.md §5a): background iff B > G and B > R (strict),
//    on the final uint8 frame. Blue-dominant agent pixels leak into the background.
//  - Green (DMC-GB green screen, 5b): HSV with H in degrees [0, 360), S and V on 0..255;
//    background iff 100 <= H <= 185, 80 <= S <= 255, 70 <= V <= 255.
//  - Segmentation (our default): background iff the pixel shows the skybox (seg id -1) or a floor
//    geom (a plane with the "grid" material; optional). Agent geoms never are, so nothing leaks.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <mujoco/mujoco.h>

namespace hrssm::distract {

enum class KeyRule { Segmentation, Blue, Green };

// "segmentation" | "blue" | "green"; UsageError otherwise.
KeyRule parse_key_rule(const std::string& name);

inline bool blue_key(uint8_t r, uint8_t g, uint8_t b) { return b > g && b > r; }
bool green_key(uint8_t r, uint8_t g, uint8_t b);

// HSV of one pixel: h in degrees [0, 360) (0 for grey), s and v in [0, 255].
void rgb_to_hsv(uint8_t r, uint8_t g, uint8_t b, double& h, double& s, double& v);

// Per-geom flags: 1 where the geom counts as floor (type plane and material "grid"; when the model
// has no "grid" material, every plane).
std::vector<uint8_t> floor_geoms(const mjModel* m);

// A configured key: computes the background mask (1 = background) of n pixels.
class BackgroundKey {
 public:
  BackgroundKey(KeyRule rule, bool floor_is_background) : rule_(rule), floor_(floor_is_background) {}

  KeyRule rule() const { return rule_; }
  bool needs_segmentation() const { return rule_ == KeyRule::Segmentation; }
  // Refreshes the per-geom table when the model changed (recompilation gives a new pointer).
  void bind(const mjModel* m);
  // rgb: n*3 bytes; seg: n ids (required for Segmentation, ignored otherwise).
  void mask(const uint8_t* rgb, const int32_t* seg, int n, std::vector<uint8_t>& out) const;

 private:
  KeyRule rule_;
  bool floor_;
  const mjModel* bound_ = nullptr;
  std::vector<uint8_t> background_geom_;
};

// rgb[i] = frame[i] where mask[i]; frame has `channels` (1 = grey, copied to all three, or 3).
void replace_background(uint8_t* rgb, const uint8_t* mask, const uint8_t* frame, int channels, int n);

}  // namespace hrssm::distract
