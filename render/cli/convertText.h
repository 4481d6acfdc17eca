#pragma once
// Shared by the converters (USDA, MaterialX, JSON): number and array text, and the
// texture files written beside an output.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "convert.h"
#include "hdgltf/schema/value.h"

namespace hdgltf::cli {

inline std::string Num(double v) {
  if (!std::isfinite(v)) v = 0.0;
  char b[32];
  std::snprintf(b, sizeof b, "%.9g", v);
  return b;
}
inline double AsDouble(const Value& v, double fallback) {
  if (auto* d = ValueGet<double>(v)) return *d;
  if (auto* f = ValueGet<float>(v)) return *f;
  if (auto* i = ValueGet<int>(v)) return *i;
  return fallback;
}
inline std::string Quote(const std::string& s) {
  std::string o = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') o += '\\';
    o += c;
  }
  return o + "\"";
}
template <class V>
std::string Tuple(const V& v, int n) {
  std::string s = "(";
  for (int i = 0; i < n; ++i) s += (i ? ", " : "") + Num(v[i]);
  return s + ")";
}
template <class T>
std::string Array(const ValueArray<T>& a, int n) {
  std::string s = "[";
  for (std::size_t i = 0; i < a.size(); ++i) s += (i ? ", " : "") + Tuple(a[i], n);
  return s + "]";
}
inline std::string IntArray(const std::vector<int>& a) {
  std::string s = "[";
  for (std::size_t i = 0; i < a.size(); ++i) s += (i ? ", " : "") + std::to_string(a[i]);
  return s + "]";
}

// The scene's textures, written once each beside the output.
class TextureFiles {
 public:
  TextureFiles(SceneDelegate& scene, std::filesystem::path dir, std::string relDir, ConversionReport& report)
      : _scene(scene), _dir(std::move(dir)), _rel(std::move(relDir)), _report(report) {}

  /// Relative path of texture bprim `tex`'s image, written on first use; empty on failure.
  std::string FileFor(const PrimPath& tex);

 private:
  SceneDelegate& _scene;
  std::filesystem::path _dir;
  std::string _rel;
  ConversionReport& _report;
  std::map<PrimPath, std::string> _done;
  std::set<std::string> _written;
};

}  // namespace hdgltf::cli
