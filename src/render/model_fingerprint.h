// Telling compiled models apart without trusting their address (render layer, internal).
//
// An environment that recompiles its MJCF (for a style it cannot restyle in place) and frees
// the old model first may get the new mjModel at the very same address: same size, same malloc
// bin. The renderer caches GL copies of textures and meshes per model, so it keys that cache on
// a fingerprint, not on the pointer alone.
#pragma once

#include <cstdint>

#include <mujoco/mujoco.h>

namespace hrssm::render {

struct ModelFingerprint {
  uint64_t layout = 0;   // element counts and texture/mesh sizes: what mjvScene depends on
  uint64_t content = 0;  // layout plus sampled texture bytes and mesh vertices: the mjrContext

  bool operator==(const ModelFingerprint& o) const {
    return layout == o.layout && content == o.content;
  }
  bool operator!=(const ModelFingerprint& o) const { return !(*this == o); }
};

// Cheap (a few thousand sampled values): computed before every render.
ModelFingerprint fingerprint(const mjModel* m);

}  // namespace hrssm::render
