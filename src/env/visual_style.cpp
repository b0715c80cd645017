#include "env/visual_style.h"

#include <fmt/format.h>

namespace hrssm::env {

VisualStyle VisualStyle::natural_video(bool white_floor) {
  VisualStyle s;
  s.sky_mark = {0.0, 0.0, 0.0};  // black dots: no visible stars
  if (white_floor) {
    s.grid_rgb1 = {0.1, 0.1, 0.1};
    s.grid_rgb2 = {0.2, 0.2, 0.2};
    s.grid_mark = {0.1, 0.1, 0.1};
  } else {
    s.grid_rgb1 = {0.1, 0.1, 0.4};
    s.grid_rgb2 = {0.2, 0.2, 0.8};
    s.grid_mark = {0.1, 0.1, 0.4};
    s.decoration_rgba = {0.7, 0.5, 0.3, 1.0};  // orange, survives the blue colour key
  }
  return s;
}

bool VisualStyle::operator==(const VisualStyle& o) const {
  return sky_rgb1 == o.sky_rgb1 && sky_rgb2 == o.sky_rgb2 && sky_mark == o.sky_mark &&
         grid_rgb1 == o.grid_rgb1 && grid_rgb2 == o.grid_rgb2 && grid_mark == o.grid_mark &&
         self_rgba == o.self_rgba && decoration_rgba == o.decoration_rgba;
}

std::string colour_text(double v) { return fmt::format("{:.9g}", v); }

static std::string rgb(const Rgb& c) {
  return colour_text(c[0]) + " " + colour_text(c[1]) + " " + colour_text(c[2]);
}
static std::string rgba(const Rgba& c) { return rgb({c[0], c[1], c[2]}) + " " + colour_text(c[3]); }

std::string common_assets_xml(const VisualStyle& s) {
  return fmt::format(R"(
  <visual>
    <headlight ambient=".4 .4 .4" diffuse=".8 .8 .8" specular="0.1 0.1 0.1"/>
    <map znear=".01"/>
    <quality shadowsize="2048"/>
  </visual>
  <asset>
    <texture name="skybox" type="skybox" builtin="gradient" rgb1="{sky1}" rgb2="{sky2}"
             width="800" height="800" mark="random" markrgb="{skym}"/>
    <texture name="grid" type="2d" builtin="checker" rgb1="{grid1}" rgb2="{grid2}"
             width="300" height="300" mark="edge" markrgb="{gridm}"/>
    <material name="grid" texture="grid" texrepeat="1 1" texuniform="true" reflectance=".2"/>
    <material name="self" rgba="{self}"/>
    <material name="self_default" rgba=".7 .5 .3 1"/>
    <material name="self_highlight" rgba="0 .5 .3 1"/>
    <material name="effector" rgba=".7 .4 .2 1"/>
    <material name="effector_default" rgba=".7 .4 .2 1"/>
    <material name="effector_highlight" rgba="0 .5 .3 1"/>
    <material name="decoration" rgba="{deco}"/>
    <material name="eye" rgba="0 .2 1 1"/>
    <material name="target" rgba=".6 .3 .3 1"/>
    <material name="target_default" rgba=".6 .3 .3 1"/>
    <material name="target_highlight" rgba=".6 .3 .3 .4"/>
    <material name="site" rgba=".5 .5 .5 .3"/>
  </asset>
)",
                     fmt::arg("sky1", rgb(s.sky_rgb1)), fmt::arg("sky2", rgb(s.sky_rgb2)),
                     fmt::arg("skym", rgb(s.sky_mark)), fmt::arg("grid1", rgb(s.grid_rgb1)),
                     fmt::arg("grid2", rgb(s.grid_rgb2)), fmt::arg("gridm", rgb(s.grid_mark)),
                     fmt::arg("self", rgba(s.self_rgba)), fmt::arg("deco", rgba(s.decoration_rgba)));
}

}  // namespace hrssm::env
