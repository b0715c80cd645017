// EGL contexts (GPU drivers; pbuffer surface, desktop OpenGL API), loaded with dlopen.
//
// Displays are tried in this order: every EGL device (EGL_EXT_device_enumeration +
// EGL_EXT_platform_device), then Mesa's surfaceless platform (EGL_MESA_platform_surfaceless).
// The first display whose renderer is hardware wins; with an explicit --gl egl and no hardware,
// the first display that gives a working context is used.
#include "render/gl_context.h"

#include <stdexcept>

#include "common/error.h"

#ifdef HRSSM_HAVE_EGL

#include <EGL/egl.h>
#include <EGL/eglext.h>
#include <dlfcn.h>

#include <cstring>
#include <mutex>
#include <optional>
#include <vector>

namespace hrssm::render::detail {

namespace {

constexpr unsigned kGlRenderer = 0x1F01;  // GL_RENDERER
constexpr int kSurfaceSize = 16;
using GetStringFn = const unsigned char* (*)(unsigned);

struct EglApi {
  PFNEGLGETPROCADDRESSPROC get_proc = nullptr;
  PFNEGLQUERYSTRINGPROC query_string = nullptr;
  PFNEGLINITIALIZEPROC initialize = nullptr;
  PFNEGLTERMINATEPROC terminate = nullptr;
  PFNEGLBINDAPIPROC bind_api = nullptr;
  PFNEGLCHOOSECONFIGPROC choose_config = nullptr;
  PFNEGLCREATECONTEXTPROC create_context = nullptr;
  PFNEGLDESTROYCONTEXTPROC destroy_context = nullptr;
  PFNEGLCREATEPBUFFERSURFACEPROC create_pbuffer = nullptr;
  PFNEGLDESTROYSURFACEPROC destroy_surface = nullptr;
  PFNEGLMAKECURRENTPROC make_current = nullptr;
  PFNEGLGETCURRENTCONTEXTPROC current_context = nullptr;
  PFNEGLQUERYDEVICESEXTPROC query_devices = nullptr;          // may stay null
  PFNEGLGETPLATFORMDISPLAYEXTPROC platform_display = nullptr;  // may stay null
};

template <class Fn>
bool load(void* lib, const char* name, Fn& fn) {
  fn = reinterpret_cast<Fn>(dlsym(lib, name));
  return fn != nullptr;
}

// Loads libEGL with the given dlopen mode; nullopt when it or a core entry point is missing.
std::optional<EglApi> load_egl(int mode) {
  void* lib = dlopen("libEGL.so.1", RTLD_NOW | mode);
  if (!lib) return std::nullopt;
  EglApi a;
  const bool ok = load(lib, "eglGetProcAddress", a.get_proc) &&
                  load(lib, "eglQueryString", a.query_string) &&
                  load(lib, "eglInitialize", a.initialize) && load(lib, "eglTerminate", a.terminate) &&
                  load(lib, "eglBindAPI", a.bind_api) &&
                  load(lib, "eglChooseConfig", a.choose_config) &&
                  load(lib, "eglCreateContext", a.create_context) &&
                  load(lib, "eglDestroyContext", a.destroy_context) &&
                  load(lib, "eglCreatePbufferSurface", a.create_pbuffer) &&
                  load(lib, "eglDestroySurface", a.destroy_surface) &&
                  load(lib, "eglMakeCurrent", a.make_current) &&
                  load(lib, "eglGetCurrentContext", a.current_context);
  if (!ok) return std::nullopt;
  a.query_devices = reinterpret_cast<PFNEGLQUERYDEVICESEXTPROC>(a.get_proc("eglQueryDevicesEXT"));
  a.platform_display =
      reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(a.get_proc("eglGetPlatformDisplayEXT"));
  return a;
}

bool has_extension(const char* list, const char* ext) {
  if (!list) return false;
  const size_t n = std::strlen(ext);
  for (const char* p = std::strstr(list, ext); p; p = std::strstr(p + 1, ext)) {
    const bool starts = p == list || p[-1] == ' ';
    const bool ends = p[n] == '\0' || p[n] == ' ';
    if (starts && ends) return true;
  }
  return false;
}

std::vector<EGLDisplay> candidate_displays(const EglApi& a) {
  std::vector<EGLDisplay> out;
  if (!a.platform_display) return out;
  const char* client_ext = a.query_string(EGL_NO_DISPLAY, EGL_EXTENSIONS);
  if (a.query_devices && has_extension(client_ext, "EGL_EXT_platform_device")) {
    EGLint n = 0;
    if (a.query_devices(0, nullptr, &n) && n > 0) {
      std::vector<EGLDeviceEXT> devices(n);
      a.query_devices(n, devices.data(), &n);
      for (EGLint i = 0; i < n; ++i) {
        EGLDisplay d = a.platform_display(EGL_PLATFORM_DEVICE_EXT, devices[i], nullptr);
        if (d != EGL_NO_DISPLAY) out.push_back(d);
      }
    }
  }
  if (has_extension(client_ext, "EGL_MESA_platform_surfaceless")) {
    EGLDisplay d = a.platform_display(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
    if (d != EGL_NO_DISPLAY) out.push_back(d);
  }
  return out;
}

std::optional<EGLConfig> choose_config(const EglApi& a, EGLDisplay d) {
  const EGLint attribs[] = {EGL_SURFACE_TYPE, EGL_PBUFFER_BIT, EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT,
                            EGL_RED_SIZE, 8, EGL_GREEN_SIZE, 8, EGL_BLUE_SIZE, 8, EGL_ALPHA_SIZE, 8,
                            EGL_DEPTH_SIZE, 24, EGL_STENCIL_SIZE, 8, EGL_NONE};
  EGLConfig cfg = nullptr;
  EGLint n = 0;
  if (!a.choose_config(d, attribs, &cfg, 1, &n) || n < 1) return std::nullopt;
  return cfg;
}

struct Surface {
  EGLSurface surface = EGL_NO_SURFACE;
  EGLContext context = EGL_NO_CONTEXT;
};

// A pbuffer + desktop-GL context on d with cfg; both members stay null on failure.
Surface create_surface(const EglApi& a, EGLDisplay d, EGLConfig cfg) {
  Surface s;
  if (!a.bind_api(EGL_OPENGL_API)) return s;  // per thread: every new thread must bind again
  const EGLint pb[] = {EGL_WIDTH, kSurfaceSize, EGL_HEIGHT, kSurfaceSize, EGL_NONE};
  s.surface = a.create_pbuffer(d, cfg, pb);
  if (s.surface == EGL_NO_SURFACE) return s;
  s.context = a.create_context(d, cfg, EGL_NO_CONTEXT, nullptr);
  if (s.context == EGL_NO_CONTEXT) {
    a.destroy_surface(d, s.surface);
    s.surface = EGL_NO_SURFACE;
  }
  return s;
}

void destroy_surface(const EglApi& a, EGLDisplay d, const Surface& s) {
  if (a.current_context() == s.context) {
    a.make_current(d, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
  }
  a.destroy_context(d, s.context);
  a.destroy_surface(d, s.surface);
}

struct DisplayChoice {
  EGLDisplay display = EGL_NO_DISPLAY;
  EGLConfig config = nullptr;
  std::string renderer;
};

// Initialises d and makes a throwaway context to read its renderer string.
std::optional<DisplayChoice> try_display(const EglApi& a, EGLDisplay d) {
  EGLint major = 0, minor = 0;
  if (!a.initialize(d, &major, &minor)) return std::nullopt;
  auto cfg = choose_config(a, d);
  Surface s = cfg ? create_surface(a, d, *cfg) : Surface{};
  if (s.context == EGL_NO_CONTEXT) {
    a.terminate(d);
    return std::nullopt;
  }
  std::optional<DisplayChoice> choice;
  if (a.make_current(d, s.surface, s.surface, s.context)) {
    auto get_string = reinterpret_cast<GetStringFn>(a.get_proc("glGetString"));
    const unsigned char* r = get_string ? get_string(kGlRenderer) : nullptr;
    choice = DisplayChoice{d, *cfg, r ? reinterpret_cast<const char*>(r) : ""};
  }
  destroy_surface(a, d, s);
  if (!choice) a.terminate(d);
  return choice;
}

// First hardware display; with accept_software, else the first working one. Losers are terminated.
std::optional<DisplayChoice> pick_display(const EglApi& a, bool accept_software) {
  std::optional<DisplayChoice> fallback;
  for (EGLDisplay d : candidate_displays(a)) {
    auto c = try_display(a, d);
    if (!c) continue;
    if (!is_software_renderer(c->renderer)) {
      if (fallback && fallback->display != d) a.terminate(fallback->display);
      return c;
    }
    if (accept_software && !fallback) {
      fallback = c;
    } else if (!fallback || fallback->display != d) {
      a.terminate(d);
    }
  }
  return fallback;
}

struct EglProcess {
  EglApi api;
  DisplayChoice display;
};

EglProcess* g_egl = nullptr;  // set once by load_egl_globally (under the backend mutex)

class EglGlContext final : public GlContext {
 public:
  explicit EglGlContext(const EglProcess& p) : p_(p) {
    s_ = create_surface(p_.api, p_.display.display, p_.display.config);
    if (s_.context == EGL_NO_CONTEXT) throw std::runtime_error("render: eglCreateContext failed");
    make_current();
  }
  ~EglGlContext() override { destroy_surface(p_.api, p_.display.display, s_); }
  void make_current() override {
    if (p_.api.current_context() == s_.context) return;
    if (!p_.api.make_current(p_.display.display, s_.surface, s_.surface, s_.context)) {
      throw std::runtime_error("render: eglMakeCurrent failed");
    }
  }
  void* proc(const char* name) override { return reinterpret_cast<void*>(p_.api.get_proc(name)); }
  GlBackend backend() const override { return GlBackend::EGL; }

 private:
  const EglProcess& p_;
  Surface s_;
};

}  // namespace

bool egl_hardware_available() {
  auto api = load_egl(RTLD_LOCAL);
  if (!api) return false;
  auto choice = pick_display(*api, /*accept_software=*/false);
  if (!choice) return false;
  api->terminate(choice->display);
  return true;
}

void load_egl_globally() {
  if (g_egl) return;
  auto api = load_egl(RTLD_GLOBAL);
  // Requested (--gl egl) but absent: the user's choice, so a usage error with the way out.
  if (!api) throw UsageError("GL backend 'egl': cannot load libEGL.so.1 (install libegl1, or use --gl osmesa)");
  auto choice = pick_display(*api, /*accept_software=*/true);
  if (!choice)
    throw UsageError("GL backend 'egl': no EGL display on this machine can create an OpenGL context "
                     "(use --gl osmesa, or --gl auto)");
  g_egl = new EglProcess{*api, *choice};  // lives for the whole process, like the GL loader
}

std::unique_ptr<GlContext> make_egl_context() {
  if (!g_egl) throw std::runtime_error("render: EGL backend used before it was loaded");
  return std::make_unique<EglGlContext>(*g_egl);
}

}  // namespace hrssm::render::detail

#else  // !HRSSM_HAVE_EGL

namespace hrssm::render::detail {

bool egl_hardware_available() { return false; }
void load_egl_globally() {
  throw UsageError("GL backend 'egl': this build has no EGL support (EGL headers were not found; use --gl osmesa)");
}
std::unique_ptr<GlContext> make_egl_context() { load_egl_globally(); return nullptr; }

}  // namespace hrssm::render::detail

#endif
