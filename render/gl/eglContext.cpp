#include "eglContext.h"

#include <cstdlib>
#include <cstring>
#include <vector>

#include <epoxy/egl.h>
#include <epoxy/gl.h>

namespace hdgltf::gl {

// EGL displays are process-wide: eglTerminate would invalidate every other context on the
// display (several render delegates, e.g. Python scenes) and unload the driver, whose global
// state then shows up as leaks. Displays stay initialized for the life of the process; only
// contexts are created and destroyed.
namespace {

bool HasExtension(const char* list, const char* ext) {
  if (!list) return false;
  const std::size_t n = std::strlen(ext);
  for (const char* p = list; (p = std::strstr(p, ext)); p += n) {
    if ((p == list || p[-1] == ' ') && (p[n] == ' ' || p[n] == '\0')) return true;
  }
  return false;
}

struct Candidate {
  std::string name;
  EGLDisplay display;
};

std::vector<Candidate> Displays() {
  std::vector<Candidate> out;
  const char* forced = std::getenv("HDGLTF_EGL_PLATFORM");
  const std::string want = forced ? forced : "";
  const char* clientExts = eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
  if ((want.empty() || want == "device") && HasExtension(clientExts, "EGL_EXT_platform_device") &&
      HasExtension(clientExts, "EGL_EXT_device_enumeration")) {
    EGLDeviceEXT devices[16];
    EGLint count = 0;
    if (eglQueryDevicesEXT(16, devices, &count)) {
      // Hardware devices first: Mesa lists its software device too.
      for (int pass = 0; pass < 2; ++pass) {
        for (EGLint i = 0; i < count; ++i) {
          const char* devExts = eglQueryDeviceStringEXT(devices[i], EGL_EXTENSIONS);
          const bool software = HasExtension(devExts, "EGL_MESA_device_software");
          if (software != (pass == 1)) continue;
          EGLDisplay d = eglGetPlatformDisplayEXT(EGL_PLATFORM_DEVICE_EXT, devices[i], nullptr);
          if (d != EGL_NO_DISPLAY) out.push_back({std::string("device ") + std::to_string(i) + (software ? " (software)" : ""), d});
        }
      }
    }
  }
  if ((want.empty() || want == "surfaceless") && HasExtension(clientExts, "EGL_MESA_platform_surfaceless")) {
    EGLDisplay d = eglGetPlatformDisplayEXT(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
    if (d != EGL_NO_DISPLAY) out.push_back({"surfaceless", d});
  }
  if (want.empty() || want == "default") {
    EGLDisplay d = eglGetDisplay(EGL_DEFAULT_DISPLAY);
    if (d != EGL_NO_DISPLAY) out.push_back({"default", d});
  }
  return out;
}

}  // namespace


EglContext::~EglContext() {
  if (!_display) return;
  // Another delegate's context may be current on this thread: leave it current.
  if (eglGetCurrentContext() == _context) eglMakeCurrent(_display, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
  if (_context) eglDestroyContext(_display, _context);
}

Expected<void> EglContext::Create() {
  std::string tried;
  for (const Candidate& c : Displays()) {
    EGLint major = 0, minor = 0;
    if (!eglInitialize(c.display, &major, &minor)) {
      tried += " " + c.name + ": eglInitialize failed;";
      continue;
    }
    const char* exts = eglQueryString(c.display, EGL_EXTENSIONS);
    if (!HasExtension(exts, "EGL_KHR_surfaceless_context") || !eglBindAPI(EGL_OPENGL_API)) {
      tried += " " + c.name + ": no surfaceless desktop GL;";
      continue;
    }
    const EGLint configAttribs[] = {EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT, EGL_NONE};
    EGLConfig config = nullptr;
    EGLint numConfigs = 0;
    const bool noConfig = HasExtension(exts, "EGL_KHR_no_config_context");
    if (!eglChooseConfig(c.display, configAttribs, &config, 1, &numConfigs) || numConfigs < 1) {
      if (!noConfig) {
        tried += " " + c.name + ": no OpenGL config;";
        continue;
      }
      config = nullptr;  // EGL_NO_CONFIG_KHR
    }
    EGLContext ctx = EGL_NO_CONTEXT;
    const int versions[][2] = {{4, 6}, {4, 5}, {4, 3}, {4, 1}};
    for (const auto& v : versions) {
      const EGLint ctxAttribs[] = {EGL_CONTEXT_MAJOR_VERSION, v[0], EGL_CONTEXT_MINOR_VERSION, v[1],
                                   EGL_CONTEXT_OPENGL_PROFILE_MASK, EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT, EGL_NONE};
      ctx = eglCreateContext(c.display, config, EGL_NO_CONTEXT, ctxAttribs);
      if (ctx != EGL_NO_CONTEXT) break;
    }
    if (ctx == EGL_NO_CONTEXT) {
      tried += " " + c.name + ": no GL 4.1+ core context;";
      continue;
    }
    if (!eglMakeCurrent(c.display, EGL_NO_SURFACE, EGL_NO_SURFACE, ctx)) {
      tried += " " + c.name + ": eglMakeCurrent failed;";
      eglDestroyContext(c.display, ctx);
      continue;
    }
    _display = c.display;
    _context = ctx;
    _description = c.name + ": " + reinterpret_cast<const char*>(glGetString(GL_VENDOR)) + " " +
                   reinterpret_cast<const char*>(glGetString(GL_RENDERER)) + ", OpenGL " +
                   reinterpret_cast<const char*>(glGetString(GL_VERSION));
    return {};
  }
  if (tried.empty()) tried = " no EGL display found (is libEGL with a driver installed?)";
  return MakeError(ErrorCode::ContextCreation, "cannot create a headless OpenGL context:" + tried);
}

bool EglContext::MakeCurrent() {
  if (!_display) return false;
  if (eglGetCurrentContext() == _context) return true;  // cheap when already current
  return eglMakeCurrent(_display, EGL_NO_SURFACE, EGL_NO_SURFACE, _context);
}

void EglContext::Release() {
  if (_display && eglGetCurrentContext() == _context) eglMakeCurrent(_display, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
}

}  // namespace hdgltf::gl
