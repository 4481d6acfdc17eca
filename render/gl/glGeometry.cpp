#include "glGeometry.h"

#include <cstring>

namespace hdgltf::gl {
namespace {

std::uint64_t Mix(std::uint64_t h, std::uint64_t v) {
  h ^= v + 0x9E3779B97F4A7C15ull + (h << 6) + (h >> 2);
  return h * 0xBF58476D1CE4E5B9ull;
}

template <class T>
std::uint64_t MixArray(std::uint64_t h, const ValueArray<T>& a) {
  return Mix(Mix(h, reinterpret_cast<std::uintptr_t>(a.data())), a.size());
}

// Which arrays the upload reads (the others do not take part in the identity).
struct Used {
  bool normals, tangents, color0, st[4];
};
Used UsedArrays(const GeometrySource& s) {
  const PrimFeatures& f = s.features;
  Used u{f.hasNormals, f.hasTangents, f.hasColor0, {}};
  for (int k = 0; k < 4; ++k) u.st[k] = (f.texcoordSets & (1u << k)) != 0;
  return u;
}

std::uint64_t KeyOf(const GeometrySource& s) {
  const Used u = UsedArrays(s);
  std::uint64_t h = Mix(std::uint64_t(s.kind), s.features.Bits());
  h = MixArray(h, s.points);
  if (u.normals) h = MixArray(h, s.normals);
  if (u.tangents) h = MixArray(h, s.tangents);
  if (u.color0) h = MixArray(h, s.color0);
  for (int k = 0; k < 4; ++k) {
    if (u.st[k]) h = MixArray(h, s.st[k]);
  }
  // FNV-1a over the indices, 4 bytes at a time.
  std::uint64_t ih = 1469598103934665603ull;
  for (std::uint32_t i : *s.indices) ih = (ih ^ i) * 1099511628211ull;
  return Mix(Mix(h, ih), s.indices->size());
}

template <class T>
bool Same(const ValueArray<T>& a, const ValueArray<T>& b) {
  return a.data() == b.data() && a.size() == b.size();
}

bool Matches(const GlGeometry& g, const GeometrySource& s) {
  const Used u = UsedArrays(s);
  if (g.kind != s.kind || g.bits != s.features.Bits() || !Same(g.srcPoints, s.points)) return false;
  if (u.normals && !Same(g.srcNormals, s.normals)) return false;
  if (u.tangents && !Same(g.srcTangents, s.tangents)) return false;
  if (u.color0 && !Same(g.srcColor0, s.color0)) return false;
  for (int k = 0; k < 4; ++k) {
    if (u.st[k] && !Same(g.srcSt[k], s.st[k])) return false;
  }
  return g.srcIndices.size() == s.indices->size() &&
         std::memcmp(g.srcIndices.data(), s.indices->data(), g.srcIndices.size() * sizeof(std::uint32_t)) == 0;
}

void Upload(GlGeometry& g, const GeometrySource& s) {
  const Used u = UsedArrays(s);
  GLuint vao = 0;
  glGenVertexArrays(1, &vao);
  g.vao.Reset(vao);
  glBindVertexArray(vao);
  auto upload = [](BufferHandle& buf, GLenum target, const void* data, std::size_t bytes) {
    GLuint b = 0;
    glGenBuffers(1, &b);
    buf.Reset(b);
    glBindBuffer(target, b);
    glBufferData(target, GLsizeiptr(bytes), data, GL_STATIC_DRAW);
  };
  auto attrib = [&](BufferHandle& buf, GLuint location, int comps, const void* data, std::size_t count, bool enable) {
    if (!enable) {
      glDisableVertexAttribArray(location);
      return;
    }
    upload(buf, GL_ARRAY_BUFFER, data, count * std::size_t(comps) * sizeof(float));
    glEnableVertexAttribArray(location);
    glVertexAttribPointer(location, comps, GL_FLOAT, GL_FALSE, 0, nullptr);
  };
  attrib(g.positions, 0, 3, s.points.data(), s.points.size(), true);
  attrib(g.normals, 1, 3, s.normals.data(), s.normals.size(), u.normals);
  attrib(g.color0, 2, 4, s.color0.data(), s.color0.size(), u.color0);
  for (int k = 0; k < 4; ++k) attrib(g.st[k], GLuint(3 + k), 2, s.st[k].data(), s.st[k].size(), u.st[k]);
  attrib(g.tangents, 7, 4, s.tangents.data(), s.tangents.size(), u.tangents);
  upload(g.indices, GL_ELEMENT_ARRAY_BUFFER, s.indices->data(), s.indices->size() * sizeof(std::uint32_t));
  glBindVertexArray(0);
  g.indexCount = GLsizei(s.indices->size());
  g.kind = s.kind;
  g.bits = s.features.Bits();
  g.srcPoints = s.points;
  if (u.normals) g.srcNormals = s.normals;
  if (u.tangents) g.srcTangents = s.tangents;
  if (u.color0) g.srcColor0 = s.color0;
  for (int k = 0; k < 4; ++k) {
    if (u.st[k]) g.srcSt[k] = s.st[k];
  }
  g.srcIndices = *s.indices;
}

}  // namespace

std::shared_ptr<GlGeometry> GlGeometryCache::Acquire(const GeometrySource& src, bool& uploaded) {
  const std::uint64_t key = KeyOf(src);
  auto [first, last] = _entries.equal_range(key);
  for (auto it = first; it != last;) {
    if (auto g = it->second.lock()) {
      if (Matches(*g, src)) {
        uploaded = false;
        return g;
      }
      ++it;
    } else {
      it = _entries.erase(it);
    }
  }
  auto g = std::make_shared<GlGeometry>();
  Upload(*g, src);
  _entries.emplace(key, g);
  uploaded = true;
  return g;
}

void GlGeometryCache::Purge() {
  for (auto it = _entries.begin(); it != _entries.end();) it = it->second.expired() ? _entries.erase(it) : std::next(it);
}

std::size_t GlGeometryCache::LiveCount() const {
  std::size_t n = 0;
  for (const auto& [key, g] : _entries) n += g.expired() ? 0 : 1;
  return n;
}

}  // namespace hdgltf::gl
