#pragma once
// Move-only RAII owners of GL object names. Create and destroy on the GL thread.
#include <utility>

#include <epoxy/gl.h>

namespace hdgltf::gl {

template <void (*Delete)(GLuint)>
class GlHandle {
 public:
  GlHandle() = default;
  explicit GlHandle(GLuint name) : _name(name) {}
  ~GlHandle() { Reset(); }
  GlHandle(GlHandle&& o) noexcept : _name(std::exchange(o._name, 0)) {}
  GlHandle& operator=(GlHandle&& o) noexcept {
    if (this != &o) {
      Reset();
      _name = std::exchange(o._name, 0);
    }
    return *this;
  }
  GlHandle(const GlHandle&) = delete;
  GlHandle& operator=(const GlHandle&) = delete;
  GLuint Get() const { return _name; }
  explicit operator bool() const { return _name != 0; }
  void Reset(GLuint name = 0) {
    if (_name) Delete(_name);
    _name = name;
  }

 private:
  GLuint _name = 0;
};

inline void DeleteBuffer(GLuint n) { glDeleteBuffers(1, &n); }
inline void DeleteVertexArray(GLuint n) { glDeleteVertexArrays(1, &n); }
inline void DeleteTexture(GLuint n) { glDeleteTextures(1, &n); }
inline void DeleteFramebuffer(GLuint n) { glDeleteFramebuffers(1, &n); }
inline void DeleteRenderbuffer(GLuint n) { glDeleteRenderbuffers(1, &n); }
inline void DeleteSampler(GLuint n) { glDeleteSamplers(1, &n); }
inline void DeleteProgram(GLuint n) { glDeleteProgram(n); }
inline void DeleteShader(GLuint n) { glDeleteShader(n); }

using BufferHandle = GlHandle<DeleteBuffer>;
using VertexArrayHandle = GlHandle<DeleteVertexArray>;
using TextureHandle = GlHandle<DeleteTexture>;
using FramebufferHandle = GlHandle<DeleteFramebuffer>;
using RenderbufferHandle = GlHandle<DeleteRenderbuffer>;
using SamplerHandle = GlHandle<DeleteSampler>;
using ProgramHandle = GlHandle<DeleteProgram>;
using ShaderHandle = GlHandle<DeleteShader>;

}  // namespace hdgltf::gl
