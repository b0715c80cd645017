// Restyling a compiled model in place (env layer).
//
// A VisualStyle only sets colours: the skybox gradient and its dots, the floor checker and its
// edge marks, and the "self" and "decoration" materials (env/visual_style.h). Recompiling the
// MJCF for a new style costs 0.2-0.4 s, almost all of it MuJoCo synthesising the 800x4800
// skybox (an asin, an acos and a rand() per pixel) and zeroing fresh buffers; DMC-GB colour
// modes pay that at every reset. restyle_model writes the bytes and colours the compiler would
// have produced straight into the model instead, from a per-process table of the skybox's
// blend weights. The result is byte-identical to a fresh compile (tests/distract/restyle_test.cpp
// checks every texture byte and material colour against one for DMC-GB presets).
//
// It uses three facts about MuJoCo 2.2.2's builtin textures (user_objects.cc, mjCTexture):
// - colours become bytes as (unsigned char)(255 * c), truncating;
// - a gradient pixel is 255 * (a * rgb1 + (1 - a) * rgb2) truncated, with the blend weight
//   a = clamp(0.5 * (1 + sqrt(2) * e / sqrt(1 + e * e)), 0, 1) of a per-pixel elevation e
//   (side faces: asin(y / |(1, x, y)|) / (pi/2); up: 1 - acos(1 / |(1, x, y)|) / (pi/2); down:
//   minus up), x, y in [-1, 1] across the face;
// - random dots are drawn with one rand() per pixel from a sequence the compiler restarts for
//   every model, so the dotted pixels are the same in every compile of a given size: the first
//   restyle finds them in the model it is given and keeps them.
#pragma once

#include <optional>
#include <vector>

#include <mujoco/mujoco.h>

#include "env/visual_style.h"

namespace hrssm::env {

// m was compiled from a document whose assets are common_assets_xml(from). Rewrites its texture
// bytes and material colours to what compiling with `to` would give and returns the ids of the
// textures whose bytes changed (the renderer must re-upload those). Returns nullopt, leaving m
// untouched, when m does not carry the common assets in the expected form or its sky dots
// cannot be told apart from the gradient; the caller then recompiles.
std::optional<std::vector<int>> restyle_model(mjModel* m, const VisualStyle& from,
                                              const VisualStyle& to);

}  // namespace hrssm::env
