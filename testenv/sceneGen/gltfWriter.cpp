#include "gltfWriter.h"

#include <algorithm>
#include <array>
#include <map>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>

#include <glm/common.hpp>
#include <glm/geometric.hpp>
#include "hdgltf/schema/pluginRegistry.h"
#include <unistd.h>

namespace hdgltf::scenegen {
using json = nlohmann::json;
namespace fs = std::filesystem;

namespace {
constexpr int kFloat = 5126;
constexpr int kUInt32 = 5125;
constexpr int kArrayBuffer = 34962;
constexpr int kElementArrayBuffer = 34963;
constexpr double kPi = 3.14159265358979323846;
}  // namespace

MeshData MakeUvSphere(int segments, int rings, float radius) {
  MeshData m;
  for (int r = 0; r <= rings; ++r) {
    const double v = double(r) / rings;
    const double phi = v * kPi;  // 0 at +Y
    for (int s = 0; s <= segments; ++s) {
      const double u = double(s) / segments;
      const double theta = u * 2.0 * kPi;
      const glm::vec3 n(float(std::sin(phi) * std::sin(theta)), float(std::cos(phi)), float(std::sin(phi) * std::cos(theta)));
      m.positions.push_back(n * radius);
      m.normals.push_back(n);
      m.uvs.push_back({float(u), float(v)});
    }
  }
  const int stride = segments + 1;
  for (int r = 0; r < rings; ++r) {
    for (int s = 0; s < segments; ++s) {
      const std::uint32_t a = r * stride + s, b = a + stride, c = b + 1, d = a + 1;
      if (r != 0) m.indices.insert(m.indices.end(), {a, b, d});
      if (r != rings - 1) m.indices.insert(m.indices.end(), {d, b, c});
    }
  }
  return m;
}

MeshData MakePlane(float size, float uvRepeat) {
  MeshData m;
  const float h = size * 0.5f;
  m.positions = {{-h, 0, -h}, {-h, 0, h}, {h, 0, h}, {h, 0, -h}};
  m.normals.assign(4, {0, 1, 0});
  m.uvs = {{0, 0}, {0, uvRepeat}, {uvRepeat, uvRepeat}, {uvRepeat, 0}};
  m.indices = {0, 1, 2, 0, 2, 3};
  return m;
}

MeshData MakeCube(float size) {
  MeshData m;
  const float h = size * 0.5f;
  const glm::vec3 axes[6] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  for (const glm::vec3& n : axes) {
    // Two tangents spanning the face, chosen so (t, b, n) is right-handed.
    const glm::vec3 t = std::abs(n.y) > 0.5f ? glm::vec3(1, 0, 0) : glm::vec3(-n.z, 0, n.x);
    const glm::vec3 b(n.y * t.z - n.z * t.y, n.z * t.x - n.x * t.z, n.x * t.y - n.y * t.x);
    const std::uint32_t base = static_cast<std::uint32_t>(m.positions.size());
    const glm::vec2 corners[4] = {{-1, -1}, {1, -1}, {1, 1}, {-1, 1}};
    for (const glm::vec2& c : corners) {
      m.positions.push_back((n + t * c.x + b * c.y) * h);
      m.normals.push_back(n);
      m.uvs.push_back({(c.x + 1) * 0.5f, 1.0f - (c.y + 1) * 0.5f});
    }
    m.indices.insert(m.indices.end(), {base, base + 1, base + 2, base, base + 2, base + 3});
  }
  return m;
}

PolyMesh MakeQuadCube(int n, float size) {
  // Vertices on an integer lattice (exact sharing on edges), scaled at the end.
  PolyMesh m;
  std::map<std::array<int, 3>, int> index;
  auto vertex = [&](std::array<int, 3> p) {
    auto [it, inserted] = index.emplace(p, int(m.positions.size()));
    if (inserted) {
      m.positions.push_back(glm::vec3(p[0], p[1], p[2]) * (size / float(n)) - glm::vec3(size * 0.5f));
      m.uvs.push_back({0, 0});
    }
    return it->second;
  };
  // Each face: a fixed axis at 0 or n, two running axes in an order that faces outward.
  for (int axis = 0; axis < 3; ++axis) {
    for (int side = 0; side < 2; ++side) {
      const int a = (axis + 1) % 3, b = (axis + 2) % 3;
      for (int i = 0; i < n; ++i) {
        for (int j = 0; j < n; ++j) {
          int corners[4][2] = {{i, j}, {i + 1, j}, {i + 1, j + 1}, {i, j + 1}};
          m.faceVertexCounts.push_back(4);
          for (int k = 0; k < 4; ++k) {
            const int kk = side ? k : 3 - k;  // flip the winding on the low side
            std::array<int, 3> p{};
            p[axis] = side * n;
            p[a] = corners[kk][0];
            p[b] = corners[kk][1];
            const int v = vertex(p);
            m.faceVertexIndices.push_back(v);
            m.uvs[std::size_t(v)] = {float(p[a]) / n, float(p[b]) / n};
          }
        }
      }
    }
  }
  return m;
}

PolyMesh MakeCreasedQuadCube(int n, float size) {
  PolyMesh m = MakeQuadCube(n, size);
  const float h = size * 0.5f;
  auto at = [&](glm::vec3 p) {
    for (std::size_t i = 0; i < m.positions.size(); ++i) {
      if (glm::length(m.positions[i] - p) < 1e-5f * size) return int(i);
    }
    return -1;
  };
  // The 12 edges as vertex chains of n + 1 lattice points.
  for (int axis = 0; axis < 3; ++axis) {
    for (int s1 = 0; s1 < 2; ++s1) {
      for (int s2 = 0; s2 < 2; ++s2) {
        std::vector<int> chain;
        for (int t = 0; t <= n; ++t) {
          glm::vec3 p;
          p[axis] = -h + size * float(t) / float(n);
          p[(axis + 1) % 3] = s1 ? h : -h;
          p[(axis + 2) % 3] = s2 ? h : -h;
          chain.push_back(at(p));
        }
        m.creaseIndices.insert(m.creaseIndices.end(), chain.begin(), chain.end());
        m.creaseLengths.push_back(int(chain.size()));
        m.creaseWeights.push_back(10.0f);
      }
    }
  }
  for (int c = 0; c < 8; ++c) {
    m.cornerIndices.push_back(at({c & 1 ? h : -h, c & 2 ? h : -h, c & 4 ? h : -h}));
    m.cornerWeights.push_back(10.0f);
  }
  return m;
}

PolyMesh MakeHighValenceDome(int valence, int rings) {
  PolyMesh m;
  const double kPi2 = 6.283185307179586;
  m.positions.push_back({0, 1, 0});
  m.uvs.push_back({0.5f, 0.5f});
  // Ring r has 2 * valence vertices; the first ring's quads all touch the center.
  for (int r = 1; r <= rings; ++r) {
    for (int i = 0; i < 2 * valence; ++i) {
      const double a = kPi2 * i / (2.0 * valence), rad = double(r) / rings;
      m.positions.push_back({float(rad * std::cos(a)), float(1.0 - rad * rad), float(rad * std::sin(a))});
      m.uvs.push_back({float(0.5 + 0.5 * rad * std::cos(a)), float(0.5 + 0.5 * rad * std::sin(a))});
    }
  }
  auto ring = [&](int r, int i) { return 1 + (r - 1) * 2 * valence + ((i % (2 * valence)) + 2 * valence) % (2 * valence); };
  for (int i = 0; i < valence; ++i) {
    m.faceVertexCounts.push_back(4);
    m.faceVertexIndices.insert(m.faceVertexIndices.end(), {0, ring(1, 2 * i + 2), ring(1, 2 * i + 1), ring(1, 2 * i)});
  }
  for (int r = 1; r < rings; ++r) {
    for (int i = 0; i < 2 * valence; ++i) {
      m.faceVertexCounts.push_back(4);
      m.faceVertexIndices.insert(m.faceVertexIndices.end(), {ring(r, i), ring(r, i + 1), ring(r + 1, i + 1), ring(r + 1, i)});
    }
  }
  return m;
}

Rgba8Image MakeChecker(int size, int cells, glm::u8vec4 a, glm::u8vec4 b) {
  Rgba8Image img;
  img.width = img.height = size;
  img.pixels.resize(std::size_t(size) * size * 4);
  const int cell = std::max(1, size / cells);
  for (int y = 0; y < size; ++y) {
    for (int x = 0; x < size; ++x) {
      const glm::u8vec4 c = ((x / cell + y / cell) % 2) ? b : a;
      std::memcpy(&img.pixels[(std::size_t(y) * size + x) * 4], &c, 4);
    }
  }
  return img;
}

std::vector<std::uint8_t> EncodePng(const Rgba8Image& image) {
  char tmpl[] = "/tmp/hdgltf_png_XXXXXX";
  const int fd = mkstemp(tmpl);
  if (fd < 0) return {};
  close(fd);
  const std::string path = std::string(tmpl) + ".png";
  std::rename(tmpl, path.c_str());
  std::vector<std::uint8_t> bytes;
  // Encoded by the image codec plugin (hdOiio), which the registry loads on first use.
  if (auto codec = PluginRegistry::GetInstance().GetImageCodec()) {
    ImageWriteSpec spec;
    spec.width = image.width;
    spec.height = image.height;
    spec.channels = 4;
    spec.straightAlpha = true;  // written as given
    if ((*codec)->WriteFile(path, spec, image.pixels.data())) {
      std::ifstream in(path, std::ios::binary);
      bytes.assign(std::istreambuf_iterator<char>(in), {});
    }
  }
  std::remove(path.c_str());
  return bytes;
}

GltfWriter::GltfWriter() {
  _json = {{"asset", {{"version", "2.0"}, {"generator", "hdgltf sceneGen"}}},
           {"scene", 0},
           {"scenes", json::array({json{{"nodes", json::array()}}})}};
}

int GltfWriter::AddBufferView(const void* data, std::size_t bytes, int target) {
  while (_bin.size() % 4) _bin.push_back(0);
  const std::size_t offset = _bin.size();
  _bin.resize(offset + bytes);
  std::memcpy(_bin.data() + offset, data, bytes);
  json view = {{"buffer", 0}, {"byteOffset", offset}, {"byteLength", bytes}};
  if (target) view["target"] = target;
  _json["bufferViews"].push_back(view);
  return int(_json["bufferViews"].size()) - 1;
}

int GltfWriter::AddAccessor(int bufferView, int componentType, std::size_t count, const char* type,
                            const std::vector<float>& min, const std::vector<float>& max) {
  json acc = {{"bufferView", bufferView}, {"componentType", componentType}, {"count", count}, {"type", type}};
  if (!min.empty()) acc["min"] = min;
  if (!max.empty()) acc["max"] = max;
  _json["accessors"].push_back(acc);
  return int(_json["accessors"].size()) - 1;
}

int GltfWriter::AddGeometry(const MeshData& m) {
  json attrs;
  glm::vec3 lo(1e30f), hi(-1e30f);
  for (const auto& p : m.positions) {
    lo = glm::min(lo, p);
    hi = glm::max(hi, p);
  }
  attrs["POSITION"] = AddAccessor(AddBufferView(m.positions.data(), m.positions.size() * 12, kArrayBuffer), kFloat,
                                  m.positions.size(), "VEC3", {lo.x, lo.y, lo.z}, {hi.x, hi.y, hi.z});
  if (!m.normals.empty())
    attrs["NORMAL"] = AddAccessor(AddBufferView(m.normals.data(), m.normals.size() * 12, kArrayBuffer), kFloat, m.normals.size(), "VEC3");
  if (!m.uvs.empty())
    attrs["TEXCOORD_0"] = AddAccessor(AddBufferView(m.uvs.data(), m.uvs.size() * 8, kArrayBuffer), kFloat, m.uvs.size(), "VEC2");
  if (!m.colors.empty())
    attrs["COLOR_0"] = AddAccessor(AddBufferView(m.colors.data(), m.colors.size() * 16, kArrayBuffer), kFloat, m.colors.size(), "VEC4");
  if (!m.tangents.empty())
    attrs["TANGENT"] = AddAccessor(AddBufferView(m.tangents.data(), m.tangents.size() * 16, kArrayBuffer), kFloat, m.tangents.size(), "VEC4");
  if (!m.uvs1.empty())
    attrs["TEXCOORD_1"] = AddAccessor(AddBufferView(m.uvs1.data(), m.uvs1.size() * 8, kArrayBuffer), kFloat, m.uvs1.size(), "VEC2");
  json prim = {{"attributes", attrs}, {"mode", m.mode}};
  if (!m.indices.empty())
    prim["indices"] = AddAccessor(AddBufferView(m.indices.data(), m.indices.size() * 4, kElementArrayBuffer), kUInt32, m.indices.size(), "SCALAR");
  _geometries.push_back(prim);
  return int(_geometries.size()) - 1;
}

int GltfWriter::AddMesh(int geometry, int material, const std::string& name) {
  json prim = _geometries.at(geometry);
  if (material >= 0) prim["material"] = material;
  json mesh = {{"primitives", json::array({prim})}};
  if (!name.empty()) mesh["name"] = name;
  _json["meshes"].push_back(mesh);
  return int(_json["meshes"].size()) - 1;
}

int GltfWriter::AddMaterial(const json& material) {
  _json["materials"].push_back(material);
  return int(_json["materials"].size()) - 1;
}

int GltfWriter::AddImage(const Rgba8Image& image, const std::string& name) {
  ImageBlob blob{name, EncodePng(image), -1};
  blob.bufferView = AddBufferView(blob.png.data(), blob.png.size(), 0);
  _images.push_back(std::move(blob));
  _json["images"].push_back({{"name", name}, {"mimeType", "image/png"}});
  return int(_json["images"].size()) - 1;
}

int GltfWriter::AddTexture(int image, int magFilter, int minFilter, int wrapS, int wrapT) {
  _json["samplers"].push_back({{"magFilter", magFilter}, {"minFilter", minFilter}, {"wrapS", wrapS}, {"wrapT", wrapT}});
  _json["textures"].push_back({{"source", image}, {"sampler", int(_json["samplers"].size()) - 1}});
  return int(_json["textures"].size()) - 1;
}

int GltfWriter::AddCamera(const json& camera) {
  _json["cameras"].push_back(camera);
  return int(_json["cameras"].size()) - 1;
}

int GltfWriter::AddLight(const json& light) {
  auto& used = _json["extensionsUsed"];
  if (!used.is_array() || std::find(used.begin(), used.end(), "KHR_lights_punctual") == used.end()) {
    used.push_back("KHR_lights_punctual");
  }
  auto& lights = _json["extensions"]["KHR_lights_punctual"]["lights"];
  lights.push_back(light);
  return int(lights.size()) - 1;
}

int GltfWriter::AddNode(const json& node) {
  _json["nodes"].push_back(node);
  return int(_json["nodes"].size()) - 1;
}

int GltfWriter::AddRootNode(const json& node) {
  const int n = AddNode(node);
  _json["scenes"][0]["nodes"].push_back(n);
  return n;
}

void GltfWriter::AddChild(int parent, int child) { _json["nodes"][parent]["children"].push_back(child); }

std::vector<std::uint8_t> MakeGlb(const std::string& jsonText, std::vector<std::uint8_t> bin) {
  std::string text = jsonText;
  while (text.size() % 4) text.push_back(' ');
  while (bin.size() % 4) bin.push_back(0);  // chunks end on 4-byte boundaries
  std::vector<std::uint8_t> out;
  auto u32 = [&](std::uint32_t v) {
    for (int k = 0; k < 4; ++k) out.push_back(std::uint8_t(v >> (8 * k)));
  };
  const std::uint32_t total = 12 + 8 + std::uint32_t(text.size()) + (bin.empty() ? 0 : 8 + std::uint32_t(bin.size()));
  u32(0x46546C67);  // "glTF"
  u32(2);
  u32(total);
  u32(std::uint32_t(text.size()));
  u32(0x4E4F534A);  // "JSON"
  out.insert(out.end(), text.begin(), text.end());
  if (!bin.empty()) {
    u32(std::uint32_t(bin.size()));
    u32(0x004E4942);  // "BIN\0"
    out.insert(out.end(), bin.begin(), bin.end());
  }
  return out;
}

std::vector<std::uint8_t> GltfWriter::ToGlb() const {
  json j = _json;
  std::vector<std::uint8_t> bin = _bin;
  while (bin.size() % 4) bin.push_back(0);
  if (!bin.empty()) j["buffers"] = json::array({json{{"byteLength", bin.size()}}});
  for (std::size_t i = 0; i < _images.size(); ++i) j["images"][i]["bufferView"] = _images[i].bufferView;
  return MakeGlb(j.dump(), std::move(bin));
}

bool GltfWriter::Write(const std::string& path) const {
  const fs::path p(path);
  if (p.extension() == ".glb") {
    const auto bytes = ToGlb();
    std::ofstream f(path, std::ios::binary);
    f.write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
    return bool(f);
  }
  // .gltf: buffer and images as files beside it.
  json j = _json;
  const std::string binName = p.stem().string() + ".bin";
  if (!_bin.empty()) {
    j["buffers"] = json::array({json{{"byteLength", _bin.size()}, {"uri", binName}}});
    std::ofstream b(p.parent_path() / binName, std::ios::binary);
    b.write(reinterpret_cast<const char*>(_bin.data()), std::streamsize(_bin.size()));
    if (!b) return false;
  }
  for (std::size_t i = 0; i < _images.size(); ++i) {
    const std::string name = p.stem().string() + "_" + _images[i].name + ".png";
    j["images"][i] = {{"uri", name}, {"name", _images[i].name}};
    std::ofstream im(p.parent_path() / name, std::ios::binary);
    im.write(reinterpret_cast<const char*>(_images[i].png.data()), std::streamsize(_images[i].png.size()));
    if (!im) return false;
  }
  std::ofstream f(path);
  f << j.dump(1);
  return bool(f);
}

GltfWriter BuildDemoScene() {
  GltfWriter w;
  const int sphere = w.AddGeometry(MakeUvSphere(48, 24, 0.42f));
  const int n = 5;
  for (int row = 0; row < n; ++row) {
    for (int col = 0; col < n; ++col) {
      const double metallic = double(col) / (n - 1), roughness = double(row) / (n - 1);
      const int mat = w.AddMaterial({{"name", "m" + std::to_string(col) + "_r" + std::to_string(row)},
                                     {"pbrMetallicRoughness",
                                      {{"baseColorFactor", {0.9, 0.55, 0.25, 1.0}},
                                       {"metallicFactor", metallic},
                                       {"roughnessFactor", roughness}}}});
      const int mesh = w.AddMesh(sphere, mat, "sphere");
      w.AddRootNode({{"name", "sphere_m" + std::to_string(col) + "_r" + std::to_string(row)},
                     {"mesh", mesh},
                     {"translation", {(col - 2) * 1.0, 0.5 + row * 1.0, 0.0}}});
    }
  }
  const int checkerImage = w.AddImage(MakeChecker(256, 8, {200, 200, 200, 255}, {70, 70, 80, 255}), "checker");
  const int checker = w.AddTexture(checkerImage);
  const int groundMat = w.AddMaterial({{"name", "ground"},
                                       {"pbrMetallicRoughness",
                                        {{"baseColorTexture", {{"index", checker}}},
                                         {"metallicFactor", 0.0},
                                         {"roughnessFactor", 0.8}}}});
  const int ground = w.AddMesh(w.AddGeometry(MakePlane(12.0f, 6.0f)), groundMat, "ground");
  w.AddRootNode({{"name", "ground"}, {"mesh", ground}, {"translation", {0.0, 0.0, -0.6}}});
  const int cam = w.AddCamera({{"type", "perspective"},
                               {"perspective", {{"yfov", 0.75}, {"znear", 0.1}, {"zfar", 100.0}}}});
  // Camera at (0, 3.2, 7.5) looking at (0, 2.4, 0): a small downward pitch about X.
  const double pitch = std::atan2(0.8, 7.5);
  w.AddRootNode({{"name", "camera"},
                 {"camera", cam},
                 {"translation", {0.0, 3.2, 7.5}},
                 {"rotation", {-std::sin(pitch / 2), 0.0, 0.0, std::cos(pitch / 2)}}});
  const int sun = w.AddLight({{"type", "directional"}, {"color", {1.0, 0.97, 0.92}}, {"intensity", 3.0}, {"name", "sun"}});
  // Sun from upper left front: rotate -Z toward (-0.5, -0.7, -0.5).
  w.AddRootNode({{"name", "sun"},
                 {"extensions", {{"KHR_lights_punctual", {{"light", sun}}}}},
                 {"rotation", {-0.3535534, -0.3535534, -0.1464466, 0.8535534}}});
  return w;
}

GltfWriter BuildTexturedQuadScene() {
  GltfWriter w;
  const int img = w.AddImage(MakeChecker(64, 4, {230, 40, 40, 255}, {40, 40, 230, 255}), "checker");
  const int tex = w.AddTexture(img, 9728, 9728);  // NEAREST: crisp cells
  const int mat = w.AddMaterial({{"name", "checker"},
                                 {"pbrMetallicRoughness",
                                  {{"baseColorTexture", {{"index", tex}}}, {"metallicFactor", 0.0}, {"roughnessFactor", 1.0}}}});
  MeshData quad = MakePlane(2.0f, 1.0f);
  const int mesh = w.AddMesh(w.AddGeometry(quad), mat, "quad");
  // Rotate the XZ plane to face +Z (the camera).
  w.AddRootNode({{"name", "quad"}, {"mesh", mesh}, {"rotation", {0.7071068, 0.0, 0.0, 0.7071068}}});
  const int cam = w.AddCamera({{"type", "perspective"}, {"perspective", {{"yfov", 0.9}, {"znear", 0.1}}}});
  w.AddRootNode({{"name", "camera"}, {"camera", cam}, {"translation", {0.0, 0.0, 2.6}}});
  return w;
}

GltfWriter BuildHierarchyScene() {
  GltfWriter w;
  const int cube = w.AddGeometry(MakeCube(1.0f));
  const int red = w.AddMaterial({{"pbrMetallicRoughness", {{"baseColorFactor", {0.8, 0.1, 0.1, 1.0}}, {"metallicFactor", 0.0}}}});
  const int green = w.AddMaterial({{"pbrMetallicRoughness", {{"baseColorFactor", {0.1, 0.8, 0.1, 1.0}}, {"metallicFactor", 0.0}}}});
  const int parent = w.AddRootNode({{"name", "parent"}, {"translation", {0.0, 0.5, 0.0}}, {"rotation", {0.0, 0.3826834, 0.0, 0.9238795}}});
  const int a = w.AddNode({{"name", "left"}, {"mesh", w.AddMesh(cube, red)}, {"translation", {-1.0, 0.0, 0.0}}});
  const int b = w.AddNode({{"name", "right"}, {"mesh", w.AddMesh(cube, green)},
                           {"matrix", {0.5, 0, 0, 0, 0, 0.5, 0, 0, 0, 0, 0.5, 0, 1.0, 0.0, 0.0, 1}}});
  w.AddChild(parent, a);
  w.AddChild(parent, b);
  const int cam = w.AddCamera({{"type", "perspective"}, {"perspective", {{"yfov", 0.8}, {"znear", 0.1}, {"zfar", 50.0}}}});
  w.AddRootNode({{"name", "camera"}, {"camera", cam}, {"translation", {0.0, 0.5, 5.0}}});
  return w;
}

GltfWriter BuildSubdivisionScene(int level, bool adaptive) {
  GltfWriter w;
  const int img = w.AddImage(MakeChecker(64, 4, {235, 235, 235, 255}, {40, 90, 200, 255}), "checker");
  const int tex = w.AddTexture(img);
  const int mat = w.AddMaterial({{"name", "checker"},
                                 {"pbrMetallicRoughness",
                                  {{"baseColorTexture", {{"index", tex}}}, {"metallicFactor", 0.0}, {"roughnessFactor", 0.5}}}});
  const int geo = w.AddGeometry(MakeCube(1.2f));
  // MakeCube: face k uses vertices 4k..4k+3; face 2 is +Y (the top).
  const nlohmann::json counts = {4, 4, 4, 4, 4, 4};
  nlohmann::json creased = {{"subdivision",
                             {{"scheme", "catmullClark"}, {"level", level}, {"adaptive", adaptive}, {"faceVertexCounts", counts},
                              {"creases", {{{"vertices", {8, 9, 10, 11, 8}}, {"sharpness", 10.0}}}}}}};
  nlohmann::json smooth = {{"subdivision", {{"scheme", "catmullClark"}, {"level", level}, {"adaptive", adaptive}, {"faceVertexCounts", counts}}}};
  w.AddRootNode({{"name", "creased"}, {"mesh", w.AddMesh(geo, mat, "cube")}, {"translation", {-0.85, 0.0, 0.0}}, {"extras", creased}});
  w.AddRootNode({{"name", "smooth"}, {"mesh", w.AddMesh(geo, mat, "cube")}, {"translation", {0.85, 0.0, 0.0}}, {"extras", smooth}});
  const int cam = w.AddCamera({{"type", "perspective"}, {"perspective", {{"yfov", 0.7}, {"znear", 0.1}, {"zfar", 50.0}}}});
  // Camera up and to the front, looking down at the pair.
  const double pitch = 0.45;
  w.AddRootNode({{"name", "camera"},
                 {"camera", cam},
                 {"translation", {0.0, 2.1, 4.2}},
                 {"rotation", {-std::sin(pitch / 2), 0.0, 0.0, std::cos(pitch / 2)}}});
  return w;
}

namespace {
// A quad in the XY plane facing +Z, centered at (x, y, z).
int Quad(GltfWriter& w, int geometry, int material, const std::string& name, double x, double y, double z) {
  return w.AddRootNode({{"name", name}, {"mesh", w.AddMesh(geometry, material, name)}, {"translation", {x, y, z}},
                        {"rotation", {0.7071068, 0.0, 0.0, 0.7071068}}});
}
}  // namespace

GltfWriter BuildAlphaModesScene() {
  GltfWriter w;
  Rgba8Image ramp;
  ramp.width = 64;
  ramp.height = 8;
  for (int y = 0; y < ramp.height; ++y) {
    for (int x = 0; x < ramp.width; ++x) {
      const std::uint8_t a = std::uint8_t(x * 255 / (ramp.width - 1));
      ramp.pixels.insert(ramp.pixels.end(), {230, 60, 40, a});
    }
  }
  const int rampTex = w.AddTexture(w.AddImage(ramp, "ramp"), 9729, 9729, 33071, 33071);
  const int wallTex = w.AddTexture(w.AddImage(MakeChecker(64, 8, {220, 220, 220, 255}, {30, 30, 30, 255}), "wall"));
  const int quad = w.AddGeometry(MakePlane(1.0f, 1.0f));
  const int wallGeo = w.AddGeometry(MakePlane(4.0f, 4.0f));
  const int wall = w.AddMaterial({{"name", "wall"}, {"pbrMetallicRoughness", {{"baseColorTexture", {{"index", wallTex}}}, {"metallicFactor", 0.0}}}});
  Quad(w, wallGeo, wall, "wall", 0.0, 0.0, -0.5);
  const char* modes[3] = {"OPAQUE", "MASK", "BLEND"};
  for (int i = 0; i < 3; ++i) {
    const int mat = w.AddMaterial({{"name", modes[i]},
                                   {"alphaMode", modes[i]},
                                   {"alphaCutoff", 0.5},
                                   {"pbrMetallicRoughness", {{"baseColorTexture", {{"index", rampTex}}}, {"metallicFactor", 0.0}, {"roughnessFactor", 1.0}}}});
    Quad(w, quad, mat, std::string("quad_") + modes[i], (i - 1) * 1.15, 0.0, 0.0);
  }
  const int cam = w.AddCamera({{"type", "perspective"}, {"perspective", {{"yfov", 0.6}, {"znear", 0.1}, {"zfar", 20.0}}}});
  w.AddRootNode({{"name", "camera"}, {"camera", cam}, {"translation", {0.0, 0.0, 3.6}}});
  return w;
}

GltfWriter BuildMaterialVariantsScene() {
  GltfWriter w;
  const int quad = w.AddGeometry(MakePlane(1.0f, 1.0f));
  auto flat = [&](const char* name, glm::dvec3 c, bool doubleSided) {
    return w.AddMaterial({{"name", name}, {"doubleSided", doubleSided},
                          {"pbrMetallicRoughness", {{"baseColorFactor", {c.x, c.y, c.z, 1.0}}, {"metallicFactor", 0.0}, {"roughnessFactor", 1.0}}}});
  };
  const int red = flat("red", {0.8, 0.1, 0.1}, false), blue = flat("blue", {0.1, 0.1, 0.8}, false);
  const int green = flat("green", {0.1, 0.8, 0.1}, true);
  const int checker = w.AddTexture(w.AddImage(MakeChecker(64, 8, {240, 240, 240, 255}, {20, 20, 20, 255}), "checker"));
  const int textured = w.AddMaterial({{"name", "textured"}, {"pbrMetallicRoughness", {{"baseColorTexture", {{"index", checker}}}, {"metallicFactor", 0.0}}}});
  // Variants 0 "green", 1 "textured", 2 "unused" (mapped by no primitive).
  w.Json()["extensions"]["KHR_materials_variants"] = {{"variants", {{{"name", "green"}}, {{"name", "textured"}}, {{"name", "unused"}}}}};
  w.Json()["extensionsUsed"] = {"KHR_materials_variants"};
  const char* names[3] = {"left", "middle", "right"};
  for (int i = 0; i < 3; ++i) {
    const int mesh = w.AddMesh(quad, i == 1 ? blue : red, names[i]);
    auto& prim = w.Json()["meshes"][std::size_t(mesh)]["primitives"][0];
    if (i == 0) prim["extensions"]["KHR_materials_variants"]["mappings"] = {{{"material", green}, {"variants", {0}}}, {{"material", textured}, {"variants", {1}}}};
    if (i == 2) prim["extensions"]["KHR_materials_variants"]["mappings"] = {{{"material", green}, {"variants", {0, 1}}}};
    w.AddRootNode({{"name", names[i]}, {"mesh", mesh}, {"translation", {(i - 1) * 1.15, 0.0, 0.0}}, {"rotation", {0.7071068, 0.0, 0.0, 0.7071068}}});
  }
  const int cam = w.AddCamera({{"type", "perspective"}, {"perspective", {{"yfov", 0.6}, {"znear", 0.1}, {"zfar", 20.0}}}});
  w.AddRootNode({{"name", "camera"}, {"camera", cam}, {"translation", {0.0, 0.0, 3.6}}});
  return w;
}

GltfWriter BuildDoubleSidedScene() {
  GltfWriter w;
  const int quad = w.AddGeometry(MakePlane(1.0f, 1.0f));
  const int single = w.AddMaterial({{"name", "single"}, {"pbrMetallicRoughness", {{"baseColorFactor", {0.9, 0.3, 0.2, 1.0}}, {"metallicFactor", 0.0}}}});
  const int twoSided = w.AddMaterial({{"name", "double"}, {"doubleSided", true},
                                      {"pbrMetallicRoughness", {{"baseColorFactor", {0.2, 0.5, 0.9, 1.0}}, {"metallicFactor", 0.0}}}});
  // Quads face -Z (rotated 180 degrees about Y after facing +Z): the camera at +Z sees their backs.
  for (int i = 0; i < 2; ++i) {
    w.AddRootNode({{"name", i ? "double" : "single"},
                   {"mesh", w.AddMesh(quad, i ? twoSided : single)},
                   {"translation", {i ? 0.65 : -0.65, 0.0, 0.0}},
                   {"rotation", {0.0, 0.7071068, -0.7071068, 0.0}}});
  }
  const int cam = w.AddCamera({{"type", "perspective"}, {"perspective", {{"yfov", 0.7}, {"znear", 0.1}, {"zfar", 20.0}}}});
  w.AddRootNode({{"name", "camera"}, {"camera", cam}, {"translation", {0.0, 0.0, 2.4}}});
  return w;
}

GltfWriter BuildPunctualLightsScene() {
  GltfWriter w;
  const int gray = w.AddMaterial({{"name", "gray"}, {"pbrMetallicRoughness", {{"baseColorFactor", {0.7, 0.7, 0.7, 1.0}}, {"metallicFactor", 0.0}, {"roughnessFactor", 0.6}}}});
  w.AddRootNode({{"name", "ground"}, {"mesh", w.AddMesh(w.AddGeometry(MakePlane(8.0f, 1.0f)), gray)}});
  const int sphere = w.AddGeometry(MakeUvSphere(32, 16, 0.4f));
  for (int i = 0; i < 3; ++i) w.AddRootNode({{"name", "sphere" + std::to_string(i)}, {"mesh", w.AddMesh(sphere, gray)}, {"translation", {(i - 1) * 1.2, 0.4, 0.0}}});
  const int point = w.AddLight({{"type", "point"}, {"color", {1.0, 0.6, 0.3}}, {"intensity", 6.0}, {"range", 3.0}, {"name", "point"}});
  w.AddRootNode({{"name", "point"}, {"translation", {-1.2, 1.4, 0.8}}, {"extensions", {{"KHR_lights_punctual", {{"light", point}}}}}});
  const int spot = w.AddLight({{"type", "spot"}, {"color", {0.4, 0.7, 1.0}}, {"intensity", 20.0}, {"name", "spot"},
                               {"spot", {{"innerConeAngle", 0.25}, {"outerConeAngle", 0.45}}}});
  // Straight down onto the right sphere: rotate -Z to -Y (90 degrees about X).
  w.AddRootNode({{"name", "spot"}, {"translation", {1.2, 2.5, 0.0}}, {"rotation", {-0.7071068, 0.0, 0.0, 0.7071068}},
                 {"extensions", {{"KHR_lights_punctual", {{"light", spot}}}}}});
  const int cam = w.AddCamera({{"type", "perspective"}, {"perspective", {{"yfov", 0.7}, {"znear", 0.1}, {"zfar", 50.0}}}});
  const double pitch = 0.5;
  w.AddRootNode({{"name", "camera"}, {"camera", cam}, {"translation", {0.0, 2.2, 4.0}},
                 {"rotation", {-std::sin(pitch / 2), 0.0, 0.0, std::cos(pitch / 2)}}});
  return w;
}

GltfWriter BuildSphereGridScene() {
  GltfWriter w;
  const int sphere = w.AddGeometry(MakeUvSphere(48, 24, 0.4f));
  for (int row = 0; row < 5; ++row) {
    for (int col = 0; col < 5; ++col) {
      nlohmann::json pbr;
      pbr["baseColorFactor"] = {0.9, 0.9, 0.9, 1.0};
      pbr["metallicFactor"] = col / 4.0;
      pbr["roughnessFactor"] = row / 4.0;
      nlohmann::json material;
      material["name"] = "m" + std::to_string(col) + "_r" + std::to_string(row);
      material["pbrMetallicRoughness"] = pbr;
      nlohmann::json node;
      node["name"] = "sphere_" + std::to_string(col) + "_" + std::to_string(row);
      node["mesh"] = w.AddMesh(sphere, w.AddMaterial(material));
      node["translation"] = {(col - 2) * 1.0, (row - 2) * 1.0, 0.0};
      w.AddRootNode(node);
    }
  }
  return w;
}

GltfWriter BuildMaterialSheetScene() {
  using json = nlohmann::json;
  GltfWriter w;
  auto image = [](int size, auto texel) {
    Rgba8Image img;
    img.width = img.height = size;
    for (int y = 0; y < size; ++y) {
      for (int x = 0; x < size; ++x) {
        const glm::u8vec4 c = texel((x + 0.5) / size, (y + 0.5) / size);
        img.pixels.insert(img.pixels.end(), {c.r, c.g, c.b, c.a});
      }
    }
    return img;
  };
  auto byte = [](double v) { return std::uint8_t(std::lround(std::clamp(v, 0.0, 1.0) * 255.0)); };
  const int checker = w.AddTexture(w.AddImage(MakeChecker(128, 8, {235, 200, 60, 255}, {40, 90, 200, 255}), "checker"));
  // metallicRoughness: roughness (G) rises with u, metallic (B) in horizontal bands.
  const int mr = w.AddTexture(w.AddImage(image(128, [&](double u, double v) {
    return glm::u8vec4(0, byte(0.1 + 0.8 * u), (int(v * 6) % 2) ? 255 : 0, 255);
  }), "metal_rough"));
  // Normal map of dimples: height h = sin(12 pi u) sin(6 pi v); tangent-space normal with +y = up (-v).
  const int bumps = w.AddTexture(w.AddImage(image(128, [&](double u, double v) {
    const double k = 0.35, dhdu = 12 * kPi * std::cos(12 * kPi * u) * std::sin(6 * kPi * v),
                 dhdv = 6 * kPi * std::sin(12 * kPi * u) * std::cos(6 * kPi * v);
    glm::dvec3 n(-k * dhdu / 12.0, k * dhdv / 6.0, 1.0);
    n = glm::normalize(n);
    return glm::u8vec4(byte(n.x * 0.5 + 0.5), byte(n.y * 0.5 + 0.5), byte(n.z * 0.5 + 0.5), 255);
  }), "bumps"));
  const int stripes = w.AddTexture(w.AddImage(image(64, [&](double u, double) {
    return glm::u8vec4((int(u * 10) % 2) ? 255 : 40, 255, 255, 255);
  }), "occlusion"));
  const int glow = w.AddTexture(w.AddImage(image(128, [&](double u, double v) {
    const bool on = (int(u * 16) + int(v * 8)) % 4 == 0;
    return on ? glm::u8vec4(255, 140, 30, 255) : glm::u8vec4(0, 0, 0, 255);
  }), "glow"));
  const int holes = w.AddTexture(w.AddImage(image(128, [&](double u, double v) {
    const double du = std::fmod(u * 8, 1.0) - 0.5, dv = std::fmod(v * 6, 1.0) - 0.5;
    return glm::u8vec4(220, 60, 50, du * du + dv * dv < 0.12 ? 0 : 255);
  }), "holes"));
  auto tex = [](int i) { return json{{"index", i}}; };
  auto pbr = [](json p, json extra = json::object()) {
    extra["pbrMetallicRoughness"] = std::move(p);
    return extra;
  };
  auto ext = [](const char* name, json body, json extra = json::object()) {
    extra["extensions"][name] = std::move(body);
    return extra;
  };
  const json red = {0.75, 0.12, 0.08, 1.0};
  std::vector<json> materials = {
      json::object(),
      pbr({{"baseColorTexture", tex(checker)}, {"metallicFactor", 0.0}, {"roughnessFactor", 0.5}}),
      pbr({{"baseColorFactor", {1.0, 0.77, 0.34, 1.0}}, {"metallicFactor", 1.0}, {"roughnessFactor", 0.3}}),
      pbr({{"baseColorFactor", {0.9, 0.9, 0.9, 1.0}}, {"metallicRoughnessTexture", tex(mr)}}),
      pbr({{"baseColorFactor", {0.8, 0.8, 0.8, 1.0}}, {"metallicFactor", 0.0}, {"roughnessFactor", 0.35}}, {{"normalTexture", {{"index", bumps}, {"scale", 1.0}}}}),
      pbr({{"baseColorFactor", {0.85, 0.85, 0.85, 1.0}}, {"metallicFactor", 0.0}}, {{"occlusionTexture", {{"index", stripes}, {"strength", 1.0}}}}),
      ext("KHR_materials_emissive_strength", {{"emissiveStrength", 3.0}},
          pbr({{"baseColorFactor", {0.1, 0.1, 0.1, 1.0}}, {"metallicFactor", 0.0}}, {{"emissiveTexture", tex(glow)}, {"emissiveFactor", {1.0, 1.0, 1.0}}})),
      pbr({{"metallicFactor", 0.0}, {"roughnessFactor", 0.5}}),  // COLOR_0 on its geometry
      pbr({{"baseColorTexture", tex(holes)}, {"metallicFactor", 0.0}}, {{"alphaMode", "MASK"}, {"alphaCutoff", 0.5}, {"doubleSided", true}}),
      pbr({{"baseColorFactor", {0.2, 0.6, 0.9, 0.35}}, {"metallicFactor", 0.0}, {"roughnessFactor", 0.2}}, {{"alphaMode", "BLEND"}}),
      ext("KHR_materials_unlit", json::object(), pbr({{"baseColorTexture", tex(checker)}})),
      pbr({{"baseColorTexture", {{"index", checker}, {"extensions", {{"KHR_texture_transform", {{"offset", {0.0, 0.25}}, {"rotation", 0.6}, {"scale", {3.0, 1.5}}}}}}}}, {"metallicFactor", 0.0}}),
      ext("KHR_materials_ior", {{"ior", 2.4}}, pbr({{"baseColorFactor", red}, {"metallicFactor", 0.0}, {"roughnessFactor", 0.25}})),
      ext("KHR_materials_specular", {{"specularFactor", 0.0}}, pbr({{"baseColorFactor", red}, {"metallicFactor", 0.0}, {"roughnessFactor", 0.25}})),
      ext("KHR_materials_specular", {{"specularColorFactor", {4.0, 0.5, 4.0}}}, pbr({{"baseColorFactor", {0.1, 0.1, 0.1, 1.0}}, {"metallicFactor", 0.0}, {"roughnessFactor", 0.25}})),
      ext("KHR_materials_clearcoat", {{"clearcoatFactor", 1.0}, {"clearcoatRoughnessFactor", 0.03}},
          pbr({{"baseColorFactor", red}, {"metallicFactor", 0.0}, {"roughnessFactor", 0.7}})),
  };
  MeshData sphere = MakeUvSphere(48, 24, 0.42f);
  MeshData colored = sphere;
  for (const auto& n : colored.normals) colored.colors.push_back({0.5f + 0.5f * n.x, 0.5f + 0.5f * n.y, 0.5f + 0.5f * n.z, 1.0f});
  const int geo = w.AddGeometry(sphere), geoColored = w.AddGeometry(colored);
  for (std::size_t i = 0; i < materials.size(); ++i) {
    const int col = int(i % 4), row = int(i / 4);
    w.AddRootNode({{"name", "sphere" + std::to_string(i)},
                   {"mesh", w.AddMesh(i == 7 ? geoColored : geo, w.AddMaterial(materials[i]), "sphere" + std::to_string(i))},
                   {"translation", {(col - 1.5) * 1.0, (1.5 - row) * 1.0, 0.0}}});
  }
  w.Json()["extensionsUsed"] = {"KHR_materials_emissive_strength", "KHR_materials_unlit", "KHR_texture_transform", "KHR_materials_ior",
                                "KHR_materials_specular", "KHR_materials_clearcoat"};
  const int cam = w.AddCamera({{"type", "perspective"}, {"perspective", {{"yfov", 0.62}, {"aspectRatio", 1.0}, {"znear", 0.1}, {"zfar", 50.0}}}});
  w.AddRootNode({{"name", "camera"}, {"camera", cam}, {"translation", {0.0, 0.0, 7.0}}});
  const int light = w.AddLight({{"type", "directional"}, {"intensity", 2.5}});
  w.AddRootNode({{"name", "key"}, {"extensions", {{"KHR_lights_punctual", {{"light", light}}}}}, {"rotation", {-0.28, -0.28, 0.0, 0.92}}});
  return w;
}

GltfWriter BuildLargeScene(int meshes, int materials, int textures, int segments) {
  GltfWriter w;
  // Textures: noisy color gradients (PNG compresses them about as well as real albedo maps).
  std::vector<int> tex;
  for (int t = 0; t < textures; ++t) {
    Rgba8Image img;
    img.width = img.height = 512;
    img.pixels.resize(512u * 512u * 4u);
    std::uint32_t h = 2166136261u ^ std::uint32_t(t);
    for (int y = 0; y < 512; ++y) {
      for (int x = 0; x < 512; ++x) {
        h = (h ^ std::uint32_t(x * 31 + y)) * 16777619u;
        std::uint8_t* p = &img.pixels[(std::size_t(y) * 512 + std::size_t(x)) * 4];
        p[0] = std::uint8_t((x / 2 + t * 5) & 255);
        p[1] = std::uint8_t((y / 2 + (h & 15)) & 255);
        p[2] = std::uint8_t(((x + y) / 4 + (h >> 28)) & 255);
        p[3] = 255;
      }
    }
    tex.push_back(w.AddTexture(w.AddImage(img, "large" + std::to_string(t))));
  }
  std::vector<int> mats;
  for (int m = 0; m < materials; ++m) {
    mats.push_back(w.AddMaterial({{"name", "large" + std::to_string(m)},
                                  {"pbrMetallicRoughness", {{"baseColorTexture", {{"index", tex[std::size_t(m) % tex.size()]}}},
                                                            {"metallicFactor", double(m % 10) / 9.0},
                                                            {"roughnessFactor", 0.2 + 0.6 * double(m % 7) / 6.0}}}}));
  }
  const int side = int(std::ceil(std::sqrt(double(meshes))));
  for (int i = 0; i < meshes; ++i) {
    // Every mesh is its own geometry (no sharing), slightly different so none is a copy.
    MeshData sphere = MakeUvSphere(segments, segments + 1, 0.4f + 0.05f * float(i % 5));
    const int mesh = w.AddMesh(w.AddGeometry(sphere), mats[std::size_t(i) % mats.size()], "m" + std::to_string(i));
    w.AddRootNode({{"name", "n" + std::to_string(i)}, {"mesh", mesh}, {"translation", {double(i % side), 0.0, double(i / side)}}});
  }
  return w;
}

}  // namespace hdgltf::scenegen
