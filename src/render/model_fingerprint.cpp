#include "render/model_fingerprint.h"

#include <initializer_list>

namespace hrssm::render {

namespace {

// FNV-1a over 64-bit words.
struct Hasher {
  uint64_t h = 1469598103934665603ull;
  void add(uint64_t v) {
    for (int i = 0; i < 8; ++i, v >>= 8) {
      h ^= v & 0xff;
      h *= 1099511628211ull;
    }
  }
  void add_ints(const int* p, int n) {
    for (int i = 0; i < n; ++i) add(static_cast<uint32_t>(p[i]));
  }
};

// Adds up to `samples` evenly spaced bytes of [p, p + n), always including the last one.
void add_sampled(Hasher& hash, const uint8_t* p, int64_t n, int64_t samples) {
  if (n <= 0) return;
  int64_t step = n > samples ? n / samples : 1;
  if (step > 1 && step % 3 == 0) ++step;  // RGB data: let the samples walk through the channels
  for (int64_t i = 0; i < n; i += step) hash.add(p[i]);
  hash.add(p[n - 1]);
}

constexpr int64_t kTextureSamples = 4096;
constexpr int64_t kMeshSamples = 1024;

}  // namespace

ModelFingerprint fingerprint(const mjModel* m) {
  Hasher layout;
  for (int n : {m->nbody, m->ngeom, m->nsite, m->ntendon, m->nlight, m->ncam, m->nmat, m->ntex,
                m->ntexdata, m->nmesh, m->nmeshvert, m->nskin, m->nskinvert, m->nhfield,
                m->nhfielddata}) {
    layout.add(static_cast<uint32_t>(n));
  }
  layout.add_ints(m->tex_width, m->ntex);
  layout.add_ints(m->tex_height, m->ntex);
  layout.add_ints(m->tex_type, m->ntex);

  Hasher content = layout;
  add_sampled(content, m->tex_rgb, m->ntexdata, kTextureSamples);
  add_sampled(content, reinterpret_cast<const uint8_t*>(m->mesh_vert),
              int64_t(m->nmeshvert) * 3 * sizeof(float), kMeshSamples);
  add_sampled(content, reinterpret_cast<const uint8_t*>(m->hfield_data),
              int64_t(m->nhfielddata) * sizeof(float), kMeshSamples);
  return {layout.h, content.h};
}

}  // namespace hrssm::render
