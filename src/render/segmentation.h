// Decoding MuJoCo's id-colour segmentation pass (render layer).
//
// With scn.flags[mjRND_SEGMENT] and [mjRND_IDCOLOR] set, MuJoCo 2.2.2 draws every scene geom
// unlit in the colour (segid + 1) spread over the R, G, B bytes (R = low byte), and clears the
// background (skybox) to black, i.e. 0. segid indexes scn.geoms; objtype/objid say what it shows.
#pragma once

#include <cstdint>
#include <vector>

#include <mujoco/mujoco.h>

namespace hrssm::render {

// Values written into segmentation images besides geom ids (>= 0).
constexpr int32_t kSegBackground = -1;  // skybox / nothing drawn
constexpr int32_t kSegNonGeom = -2;     // a drawn element that is not a model geom (site, tendon,
                                        // decoration); also unknown colours such as MSAA blends

// segid -> geom id (or kSegNonGeom) for the scene as mjv_updateScene left it.
void build_segid_table(const mjvScene& scn, std::vector<int32_t>& table);

// Decodes one image row of id colours into geom ids.
void decode_segmentation_row(const uint8_t* rgb, int width, const std::vector<int32_t>& table,
                             int32_t* out);

}  // namespace hrssm::render
