// Per-thread offscreen OpenGL contexts (render layer, internal).
//
// MuJoCo 2.2.2 resolves its GL entry points once per process, at the first mjr_makeContext, by
// looking for eglGetProcAddress, then OSMesaGetProcAddress, then glXGetProcAddressARB among the
// symbols visible in the global scope. The two backends are therefore loaded with dlopen at run
// time (never linked), and only the chosen one is loaded RTLD_GLOBAL; the Auto probe of EGL uses
// an RTLD_LOCAL handle so that a software-only EGL does not capture MuJoCo's loader. A process
// uses one backend for its whole life (see commit_backend).
#pragma once

#include <memory>
#include <string>

#include "render/renderer.h"

namespace hrssm::render::detail {

class GlContext {
 public:
  virtual ~GlContext() = default;
  // Makes this context current on the calling thread (no-op when it already is).
  virtual void make_current() = 0;
  // GL entry point by name, resolved through the backend's GetProcAddress.
  virtual void* proc(const char* name) = 0;
  virtual GlBackend backend() const = 0;
};

// The calling thread's context, created on first use from the committed backend. Shared so that
// renderers can tell (through a weak_ptr) whether the context their GL objects live in still exists.
std::shared_ptr<GlContext> thread_context();
// The calling thread's context if it has one (never creates one, does not make it current).
GlContext* existing_thread_context();

// Fixes the process backend (resolving Auto) the first time a context is made and returns it.
GlBackend commit_backend();

// Backend factories. Both throw std::runtime_error naming what failed.
std::unique_ptr<GlContext> make_osmesa_context();
std::unique_ptr<GlContext> make_egl_context();

// Loads libOSMesa RTLD_GLOBAL; throws when it cannot be loaded.
void load_osmesa_globally();
// Loads libEGL RTLD_GLOBAL and picks the EGL display (first hardware device, else any working one).
// Throws when no EGL display can give an OpenGL context.
void load_egl_globally();
// True when an EGL device with a hardware (not llvmpipe/softpipe) renderer can make a context.
// Uses an RTLD_LOCAL handle; leaves no global symbols behind.
bool egl_hardware_available();

// True when a GL renderer string names a software rasteriser.
bool is_software_renderer(const std::string& renderer);

}  // namespace hrssm::render::detail
