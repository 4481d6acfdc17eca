#include "scaleScene.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <vector>

namespace hdgltf::scenegen {
namespace {

std::string Base64(const std::vector<std::uint8_t>& in) {
  static const char* kAlphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((in.size() + 2) / 3 * 4);
  for (std::size_t i = 0; i < in.size(); i += 3) {
    const std::uint32_t b = std::uint32_t(in[i]) << 16 | (i + 1 < in.size() ? std::uint32_t(in[i + 1]) << 8 : 0u) |
                            (i + 2 < in.size() ? std::uint32_t(in[i + 2]) : 0u);
    out += kAlphabet[(b >> 18) & 63];
    out += kAlphabet[(b >> 12) & 63];
    out += i + 1 < in.size() ? kAlphabet[(b >> 6) & 63] : '=';
    out += i + 2 < in.size() ? kAlphabet[b & 63] : '=';
  }
  return out;
}

std::string Num(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.9g", v);
  return b;
}

}  // namespace

const char* HierarchyName(Hierarchy h) { return h == Hierarchy::Flat ? "flat" : h == Hierarchy::Chain ? "chain" : "tree"; }

bool ParseHierarchy(const std::string& text, Hierarchy& out) {
  if (text == "flat") out = Hierarchy::Flat;
  else if (text == "chain") out = Hierarchy::Chain;
  else if (text == "tree") out = Hierarchy::Tree;
  else return false;
  return true;
}

std::string BuildScaleSceneText(const ScaleSceneSpec& spec) {
  const std::int64_t n = std::max<std::int64_t>(1, spec.nodes);
  const int geometries = std::max(1, spec.meshes), materials = std::max(1, spec.materials);
  const int gltfMeshes = std::max(geometries, materials);
  const int branching = std::max(2, spec.branching);
  const std::int64_t side = std::int64_t(std::ceil(std::sqrt(double(n))));
  const double spacing = 1.0;
  // Geometry g: a triangle whose apex height varies with g (distinct vertex data).
  std::vector<std::uint8_t> bin(std::size_t(geometries) * 36);
  for (int g = 0; g < geometries; ++g) {
    const float apex = 0.4f + 0.4f * float(g) / float(geometries);
    const float v[9] = {-0.4f, -0.4f, 0.0f, 0.4f, -0.4f, 0.0f, 0.0f, apex, 0.0f};
    std::memcpy(bin.data() + std::size_t(g) * 36, v, 36);
  }
  auto cell = [&](std::int64_t k) { return std::pair<double, double>(double(k % side) * spacing, -double(k / side) * spacing); };
  auto parentOf = [&](std::int64_t k) -> std::int64_t {
    if (k == 0 || spec.hierarchy == Hierarchy::Flat) return -1;
    return spec.hierarchy == Hierarchy::Chain ? k - 1 : (k - 1) / branching;
  };
  std::string s;
  s.reserve(std::size_t(n) * 72 + std::size_t(gltfMeshes) * 160 + bin.size() * 2 + 4096);
  s += "{\"asset\":{\"version\":\"2.0\",\"generator\":\"hdgltf scaleScene\"},\"scene\":0,\"scenes\":[{\"nodes\":[";
  bool first = true;
  for (std::int64_t k = 0; k < n; ++k) {
    if (parentOf(k) >= 0) continue;
    if (!first) s += ',';
    s += std::to_string(k);
    first = false;
  }
  s += "]}],\"nodes\":[";
  for (std::int64_t k = 0; k < n; ++k) {
    const std::int64_t p = parentOf(k);
    const auto [x, y] = cell(k);
    const auto [px, py] = p >= 0 ? cell(p) : std::pair<double, double>(0.0, 0.0);
    if (k) s += ',';
    s += "{\"name\":\"n" + std::to_string(k) + "\",\"mesh\":" + std::to_string(k % gltfMeshes) + ",\"translation\":[" + Num(x - px) + "," + Num(y - py) + ",0]";
    // Children: chain k+1; tree b*k+1 .. b*k+b.
    std::int64_t c0 = -1, c1 = -1;
    if (spec.hierarchy == Hierarchy::Chain && k + 1 < n) c0 = k + 1, c1 = k + 2;
    if (spec.hierarchy == Hierarchy::Tree && k * branching + 1 < n) c0 = k * branching + 1, c1 = std::min(n, k * branching + branching + 1);
    if (c0 >= 0) {
      s += ",\"children\":[";
      for (std::int64_t c = c0; c < c1; ++c) s += (c > c0 ? "," : "") + std::to_string(c);
      s += "]";
    }
    s += "}";
  }
  s += "],\"meshes\":[";
  for (int m = 0; m < gltfMeshes; ++m) {
    s += std::string(m ? "," : "") + "{\"primitives\":[{\"attributes\":{\"POSITION\":" + std::to_string(m % geometries) +
         "},\"material\":" + std::to_string(m % materials) + "}]}";
  }
  s += "],\"materials\":[";
  for (int m = 0; m < materials; ++m) {
    const double hue = double(m) / double(materials);
    s += std::string(m ? "," : "") + "{\"pbrMetallicRoughness\":{\"baseColorFactor\":[" + Num(0.2 + 0.7 * hue) + "," +
         Num(0.8 - 0.5 * hue) + ",0.5,1],\"metallicFactor\":0,\"roughnessFactor\":0.6}}";
  }
  s += "],\"accessors\":[";
  for (int g = 0; g < geometries; ++g) {
    const float apex = 0.4f + 0.4f * float(g) / float(geometries);
    s += std::string(g ? "," : "") + "{\"bufferView\":0,\"byteOffset\":" + std::to_string(g * 36) +
         ",\"componentType\":5126,\"count\":3,\"type\":\"VEC3\",\"min\":[-0.4,-0.4,0],\"max\":[0.4," + Num(apex) + ",0]}";
  }
  s += "],\"bufferViews\":[{\"buffer\":0,\"byteLength\":" + std::to_string(bin.size()) + "}],\"buffers\":[{\"byteLength\":" +
       std::to_string(bin.size()) + ",\"uri\":\"data:application/octet-stream;base64," + Base64(bin) + "\"}]}\n";
  return s;
}

bool WriteScaleScene(const ScaleSceneSpec& spec, const std::string& path) {
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  const std::string text = BuildScaleSceneText(spec);
  f.write(text.data(), std::streamsize(text.size()));
  return bool(f);
}

}  // namespace hdgltf::scenegen
