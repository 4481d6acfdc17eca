#include "glDisplayTransform.h"

#include "glShader.h"

namespace hdgltf::gl {
Expected<void> GlDisplayTransform::Use(const color::GpuShaderProgram& p) {
  auto it = _programs.find(p.cacheId);
  if (it == _programs.end()) {
    const std::string vs = R"GLSL(#version 410 core
void main() {
  vec2 q = vec2((gl_VertexID << 1) & 2, gl_VertexID & 2) * 2.0 - 1.0;
  gl_Position = vec4(q, 0.0, 1.0);
}
)GLSL";
    const std::string fs = "#version 410 core\n" + p.glsl + R"GLSL(
uniform sampler2D hdInput;
layout(location = 0) out vec4 hdOut;
void main() {
  hdOut = )GLSL" + p.functionName + R"GLSL((texelFetch(hdInput, ivec2(gl_FragCoord.xy), 0));
}
)GLSL";
    std::string log;
    const GLuint linked = LinkProgram(vs, fs, log);
    if (!linked) return MakeError(ErrorCode::ShaderCompile, "OCIO display shader: " + log.substr(0, log.find('\n')));
    auto prog = std::make_unique<Program>();
    prog->program.Reset(linked);
    // LUTs: 3D first, then 1D/2D (OCIO declares 1D LUTs as sampler1D when their height is 1).
    for (const auto& t : p.textures3d) {
      GLuint name = 0;
      glGenTextures(1, &name);
      glBindTexture(GL_TEXTURE_3D, name);
      glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
      glTexImage3D(GL_TEXTURE_3D, 0, GL_RGB32F, t.edge, t.edge, t.edge, 0, GL_RGB, GL_FLOAT, t.rgb.data());
      const GLint filter = t.linear ? GL_LINEAR : GL_NEAREST;
      glTexParameteri(GL_TEXTURE_3D, GL_TEXTURE_MIN_FILTER, filter);
      glTexParameteri(GL_TEXTURE_3D, GL_TEXTURE_MAG_FILTER, filter);
      for (GLenum w : {GL_TEXTURE_WRAP_S, GL_TEXTURE_WRAP_T, GL_TEXTURE_WRAP_R}) glTexParameteri(GL_TEXTURE_3D, w, GL_CLAMP_TO_EDGE);
      prog->luts.emplace_back(GL_TEXTURE_3D, TextureHandle(name));
      prog->samplers.push_back(t.samplerName);
    }
    for (const auto& t : p.textures) {
      const bool is1d = p.glsl.find("sampler1D " + t.samplerName) != std::string::npos;
      const GLenum target = is1d ? GL_TEXTURE_1D : GL_TEXTURE_2D;
      const GLint internal = t.channels == 1 ? GL_R32F : GL_RGB32F;
      const GLenum format = t.channels == 1 ? GL_RED : GL_RGB;
      GLuint name = 0;
      glGenTextures(1, &name);
      glBindTexture(target, name);
      glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
      if (is1d) glTexImage1D(target, 0, internal, t.width, 0, format, GL_FLOAT, t.values.data());
      else glTexImage2D(target, 0, internal, t.width, t.height, 0, format, GL_FLOAT, t.values.data());
      const GLint filter = t.linear ? GL_LINEAR : GL_NEAREST;
      glTexParameteri(target, GL_TEXTURE_MIN_FILTER, filter);
      glTexParameteri(target, GL_TEXTURE_MAG_FILTER, filter);
      glTexParameteri(target, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
      glTexParameteri(target, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
      prog->luts.emplace_back(target, TextureHandle(name));
      prog->samplers.push_back(t.samplerName);
    }
    it = _programs.emplace(p.cacheId, std::move(prog)).first;
  }
  _current = it->second.get();
  return {};
}

void GlDisplayTransform::Run(GLuint input, int width, int height) {
  if (!_current) return;
  if (!_vao) {
    GLuint v = 0;
    glGenVertexArrays(1, &v);
    _vao.Reset(v);
  }
  const GLuint prog = _current->program.Get();
  glUseProgram(prog);
  glActiveTexture(GL_TEXTURE0);
  glBindTexture(GL_TEXTURE_2D, input);
  glBindSampler(0, 0);
  glUniform1i(glGetUniformLocation(prog, "hdInput"), 0);
  for (std::size_t i = 0; i < _current->luts.size(); ++i) {
    glActiveTexture(GL_TEXTURE1 + GLenum(i));
    glBindTexture(_current->luts[i].first, _current->luts[i].second.Get());
    glBindSampler(GLuint(1 + i), 0);
    glUniform1i(glGetUniformLocation(prog, _current->samplers[i].c_str()), GLint(1 + i));
  }
  glViewport(0, 0, width, height);
  glDisable(GL_DEPTH_TEST);
  glDisable(GL_BLEND);
  glDisable(GL_CULL_FACE);
  glBindVertexArray(_vao.Get());
  glDrawArrays(GL_TRIANGLES, 0, 3);
  glBindVertexArray(0);
  glActiveTexture(GL_TEXTURE0);
}

}  // namespace hdgltf::gl
