#include "render/segmentation.h"

#include <algorithm>

namespace hrssm::render {

void build_segid_table(const mjvScene& scn, std::vector<int32_t>& table) {
  int max_segid = -1;
  for (int i = 0; i < scn.ngeom; ++i) max_segid = std::max(max_segid, scn.geoms[i].segid);
  table.assign(static_cast<size_t>(max_segid + 1), kSegNonGeom);
  for (int i = 0; i < scn.ngeom; ++i) {
    const mjvGeom& g = scn.geoms[i];
    if (g.segid < 0) continue;
    table[g.segid] = g.objtype == mjOBJ_GEOM ? g.objid : kSegNonGeom;
  }
}

void decode_segmentation_row(const uint8_t* rgb, int width, const std::vector<int32_t>& table,
                             int32_t* out) {
  const uint32_t n = static_cast<uint32_t>(table.size());
  for (int x = 0; x < width; ++x, rgb += 3) {
    const uint32_t code = rgb[0] | (uint32_t(rgb[1]) << 8) | (uint32_t(rgb[2]) << 16);
    if (code == 0) {
      out[x] = kSegBackground;
    } else {
      out[x] = code - 1 < n ? table[code - 1] : kSegNonGeom;
    }
  }
}

}  // namespace hrssm::render
