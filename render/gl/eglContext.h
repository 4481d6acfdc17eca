#pragma once
// Headless OpenGL through EGL: no window, no display server. Tries, in order, an EGL device
// (EGL_EXT_platform_device: NVIDIA's driver, Mesa), Mesa's surfaceless platform, then the
// default display; asks for desktop GL 4.5 core down to 4.1 and makes it current without
// a surface (EGL_KHR_surfaceless_context). $HDGLTF_EGL_PLATFORM=device|surfaceless|default
// forces one. Thread safety: a context is current on the thread that created it.
#include <string>

#include "hdgltf/schema/result.h"

namespace hdgltf::gl {

class EglContext {
 public:
  EglContext() = default;
  ~EglContext();
  EglContext(const EglContext&) = delete;
  EglContext& operator=(const EglContext&) = delete;

  Expected<void> Create();
  bool MakeCurrent();
  /// Makes no context current on this thread if this one is (another thread may take it).
  void Release();
  /// "platform: vendor renderer, GL version" for logs.
  const std::string& Describe() const { return _description; }

 private:
  void* _display = nullptr;
  void* _context = nullptr;
  std::string _description;
};

}  // namespace hdgltf::gl
