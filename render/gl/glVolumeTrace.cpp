// The reference mode's traced volumes: a KHR_materials_volume draw's mesh as a hierarchy of
// its triangles (traceMesh.h) in two buffer textures, which the reference mode's shader walks
// to follow the light through the medium (volumeTraceGlsl.cpp). Built once per geometry on the
// first traced draw: the fast path, and every material without a volume, never builds or binds
// it.
#include <glm/gtc/matrix_inverse.hpp>
#include <glm/gtc/type_ptr.hpp>

#include "glRenderPass.h"
#include "traceMesh.h"

namespace hdgltf::gl {

namespace {

// The trace copy of `g`'s triangles; traceNodeCount 0 where there is nothing to trace.
void BuildTrace(GlGeometry& g) {
  g.traceNodeCount = 0;
  if (g.kind != PrimitiveKind::Triangles) return;
  const glm::vec3* normals = g.srcNormals.size() == g.srcPoints.size() ? g.srcNormals.data() : nullptr;
  const TraceMesh mesh = BuildTraceMesh(g.srcPoints.data(), g.srcPoints.size(), normals, g.srcIndices.data(), g.srcIndices.size());
  if (mesh.nodes.empty()) return;
  auto upload = [](BufferHandle& buffer, TextureHandle& texture, const void* data, std::size_t texels, GLenum format) {
    GLuint b = 0, t = 0;
    glGenBuffers(1, &b);
    buffer.Reset(b);
    glBindBuffer(GL_TEXTURE_BUFFER, b);
    glBufferData(GL_TEXTURE_BUFFER, GLsizeiptr(texels * 16), data, GL_STATIC_DRAW);
    glBindBuffer(GL_TEXTURE_BUFFER, 0);
    glGenTextures(1, &t);
    texture.Reset(t);
    glBindTexture(GL_TEXTURE_BUFFER, t);
    glTexBuffer(GL_TEXTURE_BUFFER, format, b);
  };
  // A mesh larger than a buffer texture holds stays on the screen-space model.
  GLint maxTexels = 0;
  glGetIntegerv(GL_MAX_TEXTURE_BUFFER_SIZE, &maxTexels);
  if (mesh.triangles.size() > std::size_t(maxTexels) || mesh.nodes.size() > std::size_t(maxTexels)) return;
  upload(g.traceNodes, g.traceNodeTexture, mesh.nodes.data(), mesh.nodes.size(), GL_RGBA32I);
  upload(g.traceTriangles, g.traceTriangleTexture, mesh.triangles.data(), mesh.triangles.size(), GL_RGBA32F);
  glBindTexture(GL_TEXTURE_BUFFER, 0);
  g.traceNodeCount = int(mesh.NodeCount());
}

}  // namespace

void GlRenderPass::BindVolumeTrace(const Draw& d, GlProgram& program, const glm::dvec3& eye) {
  GlGeometry* g = d.mesh->_geometry.get();
  const bool traced = d.material->_compiled.usesVolume && g && _delegate.ReferenceTracesVolumes() &&
                      // the material's own textures must stay below the trace units
                      int(d.material->_compiled.textures.size()) <= _delegate.TraceTriangleUnit();
  if (traced && g->traceNodeCount < 0) {
    glActiveTexture(GL_TEXTURE0 + GLenum(_delegate.TraceNodeUnit()));
    BuildTrace(*g);
    _delegate.CountVolumeTraceBuild();
  }
  if (!traced || g->traceNodeCount <= 0) {
    glUniform1i(program.Location("u_traceNodeCount"), 0);
    return;
  }
  glActiveTexture(GL_TEXTURE0 + GLenum(_delegate.TraceNodeUnit()));
  glBindTexture(GL_TEXTURE_BUFFER, g->traceNodeTexture.Get());
  glActiveTexture(GL_TEXTURE0 + GLenum(_delegate.TraceTriangleUnit()));
  glBindTexture(GL_TEXTURE_BUFFER, g->traceTriangleTexture.Get());
  glUniform1i(program.Location("u_traceNodes"), _delegate.TraceNodeUnit());
  glUniform1i(program.Location("u_traceTriangles"), _delegate.TraceTriangleUnit());
  glUniform1i(program.Location("u_traceNodeCount"), g->traceNodeCount);
  // Object -> camera-relative world in double precision (the translation by -eye first), then
  // inverted: the shader's points are camera-relative.
  glm::dmat4 objectToView = *d.transform;
  objectToView[3] -= glm::dvec4(eye, 0.0);
  const glm::mat4 worldToObject(glm::inverse(objectToView));
  glUniformMatrix4fv(program.Location("u_traceWorldToObject"), 1, GL_FALSE, glm::value_ptr(worldToObject));
}

}  // namespace hdgltf::gl
