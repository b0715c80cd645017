// OSMesa (Mesa software rasteriser) contexts, loaded with dlopen so that the program never links
// libOSMesa (see gl_context.h for why).
// A build with -DHRSSM_MEDIA=OFF (HRSSM_NO_MEDIA) has no OSMesa: see the #else at the end.
#ifndef HRSSM_NO_MEDIA

#include <GL/osmesa.h>
#include <dlfcn.h>

#include <mutex>
#include <stdexcept>
#include <string>
#include <vector>

#include "render/gl_context.h"

namespace hrssm::render::detail {

namespace {

using CreateContextExtFn = OSMesaContext (*)(GLenum, GLint, GLint, GLint, OSMesaContext);
using DestroyContextFn = void (*)(OSMesaContext);
using MakeCurrentFn = GLboolean (*)(OSMesaContext, void*, GLenum, GLsizei, GLsizei);
using GetCurrentContextFn = OSMesaContext (*)();
using GetProcAddressFn = OSMESAproc (*)(const char*);

struct OSMesaApi {
  CreateContextExtFn create = nullptr;
  DestroyContextFn destroy = nullptr;
  MakeCurrentFn make_current = nullptr;
  GetCurrentContextFn current = nullptr;
  GetProcAddressFn get_proc = nullptr;
};

template <class Fn>
Fn load_symbol(void* lib, const char* name) {
  void* sym = dlsym(lib, name);
  if (!sym) throw std::runtime_error(std::string("render: libOSMesa lacks ") + name);
  return reinterpret_cast<Fn>(sym);
}

const OSMesaApi& osmesa_api() {
  static std::once_flag once;
  static OSMesaApi api;
  std::call_once(once, [] {
    void* lib = nullptr;
    for (const char* name : {"libOSMesa.so.8", "libOSMesa.so.6", "libOSMesa.so"}) {
      lib = dlopen(name, RTLD_NOW | RTLD_GLOBAL);
      if (lib) break;
    }
    if (!lib) throw std::runtime_error("render: cannot load libOSMesa (install libosmesa6)");
    api.create = load_symbol<CreateContextExtFn>(lib, "OSMesaCreateContextExt");
    api.destroy = load_symbol<DestroyContextFn>(lib, "OSMesaDestroyContext");
    api.make_current = load_symbol<MakeCurrentFn>(lib, "OSMesaMakeCurrent");
    api.current = load_symbol<GetCurrentContextFn>(lib, "OSMesaGetCurrentContext");
    api.get_proc = load_symbol<GetProcAddressFn>(lib, "OSMesaGetProcAddress");
  });
  return api;
}

// MuJoCo draws into its own framebuffer objects; the OSMesa colour buffer only has to exist.
constexpr int kSurfaceSize = 16;

class OSMesaGlContext final : public GlContext {
 public:
  OSMesaGlContext() : api_(osmesa_api()), pixels_(kSurfaceSize * kSurfaceSize * 4) {
    ctx_ = api_.create(OSMESA_RGBA, 24, 8, 0, nullptr);
    if (!ctx_) throw std::runtime_error("render: OSMesaCreateContextExt failed");
    make_current();
  }
  ~OSMesaGlContext() override {
    if (api_.current() == ctx_) api_.make_current(nullptr, nullptr, GL_UNSIGNED_BYTE, 0, 0);
    api_.destroy(ctx_);
  }
  void make_current() override {
    if (api_.current() == ctx_) return;
    if (!api_.make_current(ctx_, pixels_.data(), GL_UNSIGNED_BYTE, kSurfaceSize, kSurfaceSize)) {
      throw std::runtime_error("render: OSMesaMakeCurrent failed");
    }
  }
  void* proc(const char* name) override { return reinterpret_cast<void*>(api_.get_proc(name)); }
  GlBackend backend() const override { return GlBackend::OSMesa; }

 private:
  const OSMesaApi& api_;
  std::vector<unsigned char> pixels_;
  OSMesaContext ctx_ = nullptr;
};

}  // namespace

void load_osmesa_globally() { osmesa_api(); }

std::unique_ptr<GlContext> make_osmesa_context() { return std::make_unique<OSMesaGlContext>(); }

}  // namespace hrssm::render::detail

#else  // HRSSM_NO_MEDIA: no OSMesa headers in this build; EGL is its only backend.

#include <memory>

#include "common/error.h"
#include "render/gl_context.h"

namespace hrssm::render::detail {

namespace {
[[noreturn]] void no_osmesa() {
  throw UsageError(
      "render: this build has no OSMesa support (built with -DHRSSM_MEDIA=OFF): use --gl egl");
}
}  // namespace

void load_osmesa_globally() { no_osmesa(); }

std::unique_ptr<GlContext> make_osmesa_context() { no_osmesa(); }

}  // namespace hrssm::render::detail

#endif  // HRSSM_NO_MEDIA
