#include "env/restyle.h"

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <map>
#include <memory>
#include <mutex>

namespace hrssm::env {

namespace {

// The compiler sees the value parsed back from common_assets_xml's text, not the double in the
// VisualStyle.
double as_parsed(double v) { return std::strtod(colour_text(v).c_str(), nullptr); }

std::array<double, 3> as_parsed(const Rgb& c) {
  return {as_parsed(c[0]), as_parsed(c[1]), as_parsed(c[2])};
}

// MuJoCo's (mjtByte)(255 * c), through int: a colour above 1 then wraps as that conversion does
// on x86-64 rather than being undefined behaviour here (no built-in style has one).
uint8_t to_byte(double v) { return static_cast<uint8_t>(static_cast<int>(255 * v)); }

using Bytes3 = std::array<uint8_t, 3>;

Bytes3 to_bytes(const std::array<double, 3>& c) { return {to_byte(c[0]), to_byte(c[1]), to_byte(c[2])}; }

// Blend weight of rgb1 at a normalised elevation in [-1, 1] (MuJoCo's sigmoid-like "interp").
double blend_weight(double pos) {
  const double correction = 1.0 / std::sqrt(2.0);
  const double a = 0.5 * (1 + pos / std::sqrt(1 + pos * pos) / correction);
  return a < 0 ? 0.0 : (a > 1 ? 1.0 : a);
}

// Per-pixel blend weights of a w x w skybox face: sides (faces 0, 1, 4, 5), up (2), down (3);
// and the pixels the random dots landed on, once a model of this size has shown them (keyed by
// width alone: every skybox of common_assets_xml has the default dot probability, 0.01).
struct SkyboxTable {
  int width = 0;
  std::vector<double> side, up, down;
  bool dots_known = false;
  std::vector<int32_t> dots;  // pixel indices into the 6w x w texture

  explicit SkyboxTable(int w) : width(w), side(size_t(w) * w), up(side.size()), down(side.size()) {
    const double half_pi = 0.5 * 3.14159265358979323846;  // mjPI
    for (int r = 0; r < w; ++r) {
      for (int c = 0; c < w; ++c) {
        const double x = 2 * c / double(w - 1) - 1;
        const double y = 1 - 2 * r / double(w - 1);
        const double len = std::sqrt(1 + x * x + y * y);
        const double el_side = std::asin(y / len) / half_pi;
        const double el_up = 1 - std::acos(1.0 / len) / half_pi;
        const size_t i = size_t(r) * w + c;
        side[i] = blend_weight(el_side);
        up[i] = blend_weight(el_up);
        down[i] = blend_weight(-el_up);
      }
    }
  }

  // The weight array of face f (0..5).
  const std::vector<double>& face(int f) const { return f == 2 ? up : (f == 3 ? down : side); }
};

std::mutex& table_mutex() {
  static std::mutex mu;
  return mu;
}

// Tables by face width, built once per process and shared by every Env (the weights are ~15 MB
// for the 800-pixel skybox, so one copy, not one per env).
SkyboxTable& skybox_table(int width) {
  static std::map<int, std::unique_ptr<SkyboxTable>> tables;
  auto& t = tables[width];
  if (!t) t = std::make_unique<SkyboxTable>(width);
  return *t;
}

// Writes the gradient of (rgb1, rgb2) into a 6w x w skybox.
void paint_gradient(const SkyboxTable& t, const std::array<double, 3>& rgb1,
                    const std::array<double, 3>& rgb2, uint8_t* rgb) {
  const size_t face_px = size_t(t.width) * t.width;
  for (int f = 0; f < 6; ++f) {
    const double* a = t.face(f).data();
    uint8_t* out = rgb + 3 * face_px * f;
    for (size_t i = 0; i < face_px; ++i) {
      for (int j = 0; j < 3; ++j) out[3 * i + j] = to_byte(a[i] * rgb1[j] + (1 - a[i]) * rgb2[j]);
    }
  }
}

bool same3(const uint8_t* p, const Bytes3& b) { return p[0] == b[0] && p[1] == b[1] && p[2] == b[2]; }

void put3(uint8_t* p, const Bytes3& b) {
  p[0] = b[0];
  p[1] = b[1];
  p[2] = b[2];
}

// Finds the dotted pixels of a skybox compiled in `from`: they carry the dot colour where the
// gradient has another. False when m's skybox is not that gradient (wrong `from`), or a dot
// cannot be seen because the gradient already has the dot colour somewhere.
bool find_dots(SkyboxTable& t, const uint8_t* compiled, const VisualStyle& from) {
  const size_t px = size_t(t.width) * t.width * 6;
  std::vector<uint8_t> gradient(3 * px);
  paint_gradient(t, as_parsed(from.sky_rgb1), as_parsed(from.sky_rgb2), gradient.data());
  const Bytes3 dot = to_bytes(as_parsed(from.sky_mark));
  std::vector<int32_t> dots;
  for (size_t i = 0; i < px; ++i) {
    const uint8_t* g = &gradient[3 * i];
    const uint8_t* c = compiled + 3 * i;
    if (same3(g, dot)) return false;  // ambiguous
    if (std::memcmp(c, g, 3) == 0) continue;
    if (!same3(c, dot)) return false;  // neither gradient nor dot: not compiled from `from`
    dots.push_back(static_cast<int32_t>(i));
  }
  t.dots = std::move(dots);
  t.dots_known = true;
  return true;
}

// The checker of a 2D builtin texture: rgb1 in the top-left and bottom-right quarters, rgb2 in
// the others, the edge rows and columns in the mark colour.
void paint_checker(int w, int h, const Bytes3& c1, const Bytes3& c2, const Bytes3& mark,
                   uint8_t* rgb) {
  for (int r = 0; r < h; ++r) {
    for (int c = 0; c < w; ++c) {
      const bool edge = r == 0 || c == 0 || r == h - 1 || c == w - 1;
      const bool first = (r < h / 2) == (c < w / 2);
      put3(rgb + 3 * (size_t(r) * w + c), edge ? mark : (first ? c1 : c2));
    }
  }
}

void set_material(mjModel* m, int id, const Rgba& rgba) {
  for (int j = 0; j < 4; ++j) m->mat_rgba[4 * id + j] = static_cast<float>(as_parsed(rgba[j]));
}

}  // namespace

std::optional<std::vector<int>> restyle_model(mjModel* m, const VisualStyle& from,
                                              const VisualStyle& to) {
  const int sky = mj_name2id(m, mjOBJ_TEXTURE, "skybox");
  const int grid = mj_name2id(m, mjOBJ_TEXTURE, "grid");
  const int self = mj_name2id(m, mjOBJ_MATERIAL, "self");
  const int deco = mj_name2id(m, mjOBJ_MATERIAL, "decoration");
  if (sky < 0 || grid < 0 || self < 0 || deco < 0) return std::nullopt;
  const int w = m->tex_width[sky];
  if (m->tex_type[sky] != mjTEXTURE_SKYBOX || w < 2 || m->tex_height[sky] != 6 * w ||
      m->tex_type[grid] != mjTEXTURE_2D) {
    return std::nullopt;
  }

  std::vector<int> changed;
  const bool sky_changed =
      from.sky_rgb1 != to.sky_rgb1 || from.sky_rgb2 != to.sky_rgb2 || from.sky_mark != to.sky_mark;
  if (sky_changed) {
    uint8_t* rgb = m->tex_rgb + m->tex_adr[sky];
    const SkyboxTable* table = nullptr;
    {
      // Tables only grow and are never changed once their dots are known, so painting from
      // one needs no lock (env pool workers restyle in parallel).
      std::lock_guard<std::mutex> lock(table_mutex());
      SkyboxTable& t = skybox_table(w);
      if (!t.dots_known && !find_dots(t, rgb, from)) return std::nullopt;
      table = &t;
    }
    const SkyboxTable& t = *table;
    paint_gradient(t, as_parsed(to.sky_rgb1), as_parsed(to.sky_rgb2), rgb);
    const Bytes3 dot = to_bytes(as_parsed(to.sky_mark));
    for (int32_t i : t.dots) put3(rgb + 3 * size_t(i), dot);
    changed.push_back(sky);
  }
  if (from.grid_rgb1 != to.grid_rgb1 || from.grid_rgb2 != to.grid_rgb2 ||
      from.grid_mark != to.grid_mark) {
    paint_checker(m->tex_width[grid], m->tex_height[grid], to_bytes(as_parsed(to.grid_rgb1)),
                  to_bytes(as_parsed(to.grid_rgb2)), to_bytes(as_parsed(to.grid_mark)),
                  m->tex_rgb + m->tex_adr[grid]);
    changed.push_back(grid);
  }
  set_material(m, self, to.self_rgba);
  set_material(m, deco, to.decoration_rgba);
  return changed;
}

}  // namespace hrssm::env
