#pragma once
// Compiling and linking GLSL programs (GL thread only).
#include <string>

#include <epoxy/gl.h>

namespace hdgltf::gl {

/// Compiles and links a vertex + fragment program. Returns the program name (the caller
/// owns it), or 0 with the first line of the compiler's log in `log`.
GLuint LinkProgram(const std::string& vertex, const std::string& fragment, std::string& log);

}  // namespace hdgltf::gl
