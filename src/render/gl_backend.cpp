// Backend choice and the per-thread context registry.
#include <dlfcn.h>

#include <atomic>
#include <mutex>
#include <stdexcept>

#include "common/error.h"
#include "render/gl_context.h"

namespace hrssm::render {

namespace {

std::mutex g_backend_mutex;
GlBackend g_default = GlBackend::Auto;
// Set once the first context exists: MuJoCo's GL loader cannot be re-pointed afterwards.
bool g_committed = false;
GlBackend g_committed_backend = GlBackend::OSMesa;

#ifndef HRSSM_NO_MEDIA
GlBackend resolve_auto() {
  static const GlBackend resolved =
      detail::egl_hardware_available() ? GlBackend::EGL : GlBackend::OSMesa;
  return resolved;
}
#else
// A build with -DHRSSM_MEDIA=OFF has no OSMesa: auto is EGL, on a GPU or on any EGL display
// that works (Mesa's software one included).
GlBackend resolve_auto() { return GlBackend::EGL; }
#endif

GlBackend resolve(GlBackend b) { return b == GlBackend::Auto ? resolve_auto() : b; }

// MuJoCo picks eglGetProcAddress first if it is globally visible. If libEGL was linked into the
// program (e.g. a build without --as-needed), OSMesa cannot work: say so instead of drawing black.
void check_no_global_egl() {
  void* self = dlopen(nullptr, RTLD_NOW);
  const bool egl_visible = self && dlsym(self, "eglGetProcAddress");
  if (self) dlclose(self);
  if (egl_visible) {
    throw std::runtime_error(
        "render: libEGL is linked into this program, so MuJoCo would load GL through EGL and "
        "OSMesa contexts would not work; use --gl egl or link without libEGL");
  }
}

}  // namespace

GlBackend parse_backend(const std::string& name) {
  if (name == "auto") return GlBackend::Auto;
  if (name == "osmesa") return GlBackend::OSMesa;
  if (name == "egl") return GlBackend::EGL;
  throw UsageError("unknown GL backend '" + name + "' (expected auto, osmesa or egl)");
}

const char* backend_name(GlBackend b) {
  switch (b) {
    case GlBackend::Auto: return "auto";
    case GlBackend::OSMesa: return "osmesa";
    case GlBackend::EGL: return "egl";
  }
  return "?";
}

void set_default_backend(GlBackend b) {
  std::lock_guard<std::mutex> lock(g_backend_mutex);
  if (g_committed && resolve(b) != g_committed_backend) {
    throw UsageError(std::string("GL backend '") + backend_name(b) +
                     "' requested after rendering already started with '" +
                     backend_name(g_committed_backend) + "' (one backend per process)");
  }
  g_default = b;
}

GlBackend resolved_backend() {
  std::lock_guard<std::mutex> lock(g_backend_mutex);
  return g_committed ? g_committed_backend : resolve(g_default);
}

namespace detail {

GlBackend commit_backend() {
  std::lock_guard<std::mutex> lock(g_backend_mutex);
  if (g_committed) return g_committed_backend;
  const GlBackend b = resolve(g_default);
  if (b == GlBackend::EGL) {
    load_egl_globally();
  } else {
    check_no_global_egl();
    load_osmesa_globally();
  }
  g_committed_backend = b;
  g_committed = true;
  return b;
}

namespace {
thread_local std::shared_ptr<GlContext> t_context;
}

GlContext* existing_thread_context() { return t_context.get(); }

std::shared_ptr<GlContext> thread_context() {
  std::shared_ptr<GlContext>& ctx = t_context;
  if (!ctx) {
    const GlBackend b = commit_backend();
    ctx = b == GlBackend::EGL ? make_egl_context() : make_osmesa_context();
  }
  ctx->make_current();
  return ctx;
}

bool is_software_renderer(const std::string& renderer) {
  for (const char* word : {"llvmpipe", "softpipe", "Software", "software", "SWR", "swrast"}) {
    if (renderer.find(word) != std::string::npos) return true;
  }
  return false;
}

}  // namespace detail
}  // namespace hrssm::render
