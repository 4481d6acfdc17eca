#include "glShader.h"

#include "glResources.h"

namespace hdgltf::gl {
namespace {
GLuint CompileStage(GLenum stage, const std::string& src, std::string& log) {
  GLuint s = glCreateShader(stage);
  const char* text = src.c_str();
  glShaderSource(s, 1, &text, nullptr);
  glCompileShader(s);
  GLint ok = 0;
  glGetShaderiv(s, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    char buf[2048];
    glGetShaderInfoLog(s, sizeof buf, nullptr, buf);
    log = buf;
    glDeleteShader(s);
    return 0;
  }
  return s;
}
}  // namespace

GLuint LinkProgram(const std::string& vertex, const std::string& fragment, std::string& log) {
  ShaderHandle vs(CompileStage(GL_VERTEX_SHADER, vertex, log));
  if (!vs) return 0;
  ShaderHandle fs(CompileStage(GL_FRAGMENT_SHADER, fragment, log));
  if (!fs) return 0;
  const GLuint program = glCreateProgram();
  glAttachShader(program, vs.Get());
  glAttachShader(program, fs.Get());
  glLinkProgram(program);
  GLint ok = 0;
  glGetProgramiv(program, GL_LINK_STATUS, &ok);
  if (!ok) {
    char buf[2048];
    glGetProgramInfoLog(program, sizeof buf, nullptr, buf);
    log = buf;
    glDeleteProgram(program);
    return 0;
  }
  return program;
}

}  // namespace hdgltf::gl
