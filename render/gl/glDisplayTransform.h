#pragma once
// Runs an OpenColorIO display/view transform on the GPU: the GLSL that OCIO's GpuShaderDesc
// produced, with its LUT textures, as a full-screen pass from a float texture into another.
// Programs are cached by OCIO's processor cache id. GL thread only.
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "colorConfig.h"
#include "glResources.h"
#include "hdgltf/schema/result.h"

namespace hdgltf::gl {

class GlDisplayTransform {
 public:
  /// Makes `program` current, compiling it and uploading its LUTs on first use.
  Expected<void> Use(const color::GpuShaderProgram& program);
  /// Transforms `input` (RGBA float texture, width x height) into the color attachment 0 of
  /// the bound draw framebuffer. Precondition: Use() succeeded.
  void Run(GLuint input, int width, int height);
  std::size_t GetProgramCount() const { return _programs.size(); }

 private:
  struct Program {
    ProgramHandle program;
    std::vector<std::pair<GLenum, TextureHandle>> luts;  // target, texture; units 1..n
    std::vector<std::string> samplers;
  };
  std::map<std::string, std::unique_ptr<Program>> _programs;  // by cache id
  Program* _current = nullptr;
  VertexArrayHandle _vao;
};

}  // namespace hdgltf::gl
