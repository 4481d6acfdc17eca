#pragma once
// The validation pass's checker (validator.h): the helpers every rule uses (typed property
// access, references, ranges, lists, messages with code, severity and pointer) and the
// rules, one member per part of the document: validator.cpp (asset, extensions, buffers,
// views, accessors, cameras, images, textures, materials), validatorScene.cpp (meshes,
// nodes, scenes, skins, animations), validatorData.cpp (the rules over accessor data).
#include <algorithm>
#include <cmath>
#include <cstring>
#include <map>
#include <set>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "hdgltf/schema/result.h"

namespace hdgltf::gltf::validation {

using nlohmann::json;

inline constexpr double kPi = 3.14159265358979323846;

inline int ComponentCount(const std::string& type) {
  static const std::map<std::string, int> n = {{"SCALAR", 1}, {"VEC2", 2}, {"VEC3", 3}, {"VEC4", 4},
                                               {"MAT2", 4},   {"MAT3", 9}, {"MAT4", 16}};
  auto it = n.find(type);
  return it == n.end() ? 0 : it->second;
}

inline int ComponentSize(int componentType) {
  switch (componentType) {
    case 5120: case 5121: return 1;
    case 5122: case 5123: return 2;
    case 5125: case 5126: return 4;
    default: return 0;
  }
}

inline std::string Str(const json& v) { return v.is_string() ? v.get<std::string>() : v.dump(); }

class Checker {
 public:
  Checker(const json& root, const std::string& file, std::vector<Diagnostic>& out) : _root(root), _file(file), _out(out) {}

  void Add(const char* code, Severity severity, const std::string& pointer, const std::string& message) {
    Diagnostic d;
    d.severity = severity;
    d.message = message;
    d.file = _file;
    d.jsonPointer = pointer;
    d.code = code;
    _out.push_back(std::move(d));
  }
  void Error(const char* code, const std::string& pointer, const std::string& message) { Add(code, Severity::Error, pointer, message); }

  // The array `name` of the root (null when absent or not an array).
  const json* Array(const char* name) const {
    auto it = _root.find(name);
    return it != _root.end() && it->is_array() ? &*it : nullptr;
  }
  std::size_t Count(const char* name) const {
    const json* a = Array(name);
    return a ? a->size() : 0;
  }
  const json* Element(const char* array, const json& index) const {
    const json* a = Array(array);
    if (!a || !index.is_number_integer()) return nullptr;
    const auto i = index.get<std::int64_t>();
    return i >= 0 && std::size_t(i) < a->size() && (*a)[std::size_t(i)].is_object() ? &(*a)[std::size_t(i)] : nullptr;
  }

  enum class Kind { Object, Array, String, Integer, Number, Boolean };
  static const char* KindName(Kind k) {  // with its article
    switch (k) {
      case Kind::Object: return "an object";
      case Kind::Array: return "an array";
      case Kind::String: return "a string";
      case Kind::Integer: return "an integer";
      case Kind::Number: return "a number";
      case Kind::Boolean: return "a boolean";
    }
    return "";
  }
  static bool Is(const json& v, Kind k) {
    switch (k) {
      case Kind::Object: return v.is_object();
      case Kind::Array: return v.is_array();
      case Kind::String: return v.is_string();
      // The schema's integers: JSON numbers without a fractional part (1.0 counts).
      case Kind::Integer: return v.is_number_integer() || (v.is_number_float() && std::floor(v.get<double>()) == v.get<double>());
      case Kind::Number: return v.is_number();
      case Kind::Boolean: return v.is_boolean();
    }
    return false;
  }
  // The property `key` of `obj` when present and of kind `k` (else null; a wrong kind is
  // TYPE_MISMATCH, a missing required one UNDEFINED_PROPERTY).
  const json* Prop(const json& obj, const std::string& ptr, const char* key, Kind k, bool required = false) {
    auto it = obj.find(key);
    if (it == obj.end()) {
      if (required) Error("UNDEFINED_PROPERTY", ptr, std::string("property '") + key + "' must be defined");
      return nullptr;
    }
    if (!Is(*it, k)) {
      Error("TYPE_MISMATCH", ptr + "/" + key, "type mismatch: '" + Str(*it).substr(0, 60) + "' is not " + KindName(k));
      return nullptr;
    }
    return &*it;
  }
  // An index into the root array `array`: INVALID_INDEX, UNRESOLVED_REFERENCE.
  bool Ref(const json& v, const std::string& ptr, const char* array) {
    if (!Is(v, Kind::Integer) || v.get<double>() < 0) {
      Error("INVALID_INDEX", ptr, "index must be a non-negative integer");
      return false;
    }
    if (v.get<double>() >= double(Count(array))) {
      Error("UNRESOLVED_REFERENCE", ptr, "unresolved reference: " + std::to_string(v.get<std::int64_t>()) + " (" + array + " has " +
                                           std::to_string(Count(array)) + ")");
      return false;
    }
    return true;
  }
  bool RefProp(const json& obj, const std::string& ptr, const char* key, const char* array, bool required = false) {
    auto it = obj.find(key);
    if (it == obj.end()) {
      if (required) Error("UNDEFINED_PROPERTY", ptr, std::string("property '") + key + "' must be defined");
      return false;
    }
    return Ref(*it, ptr + "/" + key, array);
  }
  void Range(const json& obj, const std::string& ptr, const char* key, double lo, double hi, bool loOpen = false) {
    const json* v = Prop(obj, ptr, key, Kind::Number);
    if (!v) return;
    const double x = v->get<double>();
    if (x < lo || x > hi || (loOpen && x == lo)) Error("VALUE_NOT_IN_RANGE", ptr + "/" + key, "value " + Str(*v) + " is out of range");
  }
  template <class T>
  // Schema enums are anyOf(the listed values, any value of the type): another value is a
  // warning (VALUE_NOT_IN_LIST), unless the data cannot be read without one of them.
  void InList(const json& obj, const std::string& ptr, const char* key, const std::vector<T>& allowed, Severity sev = Severity::Warning) {
    auto it = obj.find(key);
    if (it == obj.end()) return;
    bool ok = false;
    for (const T& a : allowed) ok |= *it == json(a);
    if (!ok) Add("VALUE_NOT_IN_LIST", sev, ptr + "/" + key, "invalid value '" + Str(*it) + "'");
  }
  // A fixed-length numeric array.
  const json* NumberArray(const json& obj, const std::string& ptr, const char* key, std::vector<std::size_t> lengths) {
    const json* a = Prop(obj, ptr, key, Kind::Array);
    if (!a) return nullptr;
    if (std::find(lengths.begin(), lengths.end(), a->size()) == lengths.end()) {
      Error("ARRAY_LENGTH_NOT_IN_LIST", ptr + "/" + key, "invalid array length " + std::to_string(a->size()));
      return nullptr;
    }
    for (std::size_t i = 0; i < a->size(); ++i) {
      if (!(*a)[i].is_number()) {
        Error("ARRAY_TYPE_MISMATCH", ptr + "/" + key + "/" + std::to_string(i), "array element is not a number");
        return nullptr;
      }
    }
    return a;
  }
  static std::string Escape(const std::string& key) {
    std::string out;
    for (char c : key) out += c == '~' ? std::string("~0") : c == '/' ? std::string("~1") : std::string(1, c);
    return out;
  }

  static std::string FormatNumber(double v) {
    json j = v == std::floor(v) && std::abs(v) < 1e15 ? json(std::int64_t(v)) : json(v);
    return j.dump();
  }

  // The texCoord sets material `m`'s textures read.
  std::set<int> TexCoordsOf(const json& m) const {
    std::set<int> sets;
    auto add = [&](const json& owner, const char* key) {
      auto it = owner.find(key);
      if (it != owner.end() && it->is_object()) sets.insert(it->value("texCoord", 0));
    };
    if (auto pbr = m.find("pbrMetallicRoughness"); pbr != m.end() && pbr->is_object()) {
      add(*pbr, "baseColorTexture");
      add(*pbr, "metallicRoughnessTexture");
    }
    for (const char* k : {"normalTexture", "occlusionTexture", "emissiveTexture"}) add(m, k);
    return sets;
  }

  std::size_t MorphTargetsOf(const json& mesh) const {
    auto prims = mesh.find("primitives");
    if (prims == mesh.end() || !prims->is_array() || prims->empty() || !(*prims)[0].is_object()) return 0;
    auto t = (*prims)[0].find("targets");
    return t != (*prims)[0].end() && t->is_array() ? t->size() : 0;
  }

  bool RefPropLocal(const json& obj, const std::string& ptr, const char* key, const json* array) {
    auto it = obj.find(key);
    if (it == obj.end()) {
      Error("UNDEFINED_PROPERTY", ptr, std::string("property '") + key + "' must be defined");
      return false;
    }
    if (!Is(*it, Kind::Integer) || it->get<double>() < 0) {
      Error("INVALID_INDEX", ptr + "/" + key, "index must be a non-negative integer");
      return false;
    }
    if (!array || it->get<double>() >= double(array->size())) {
      Error("UNRESOLVED_REFERENCE", ptr + "/" + key, "unresolved reference: " + Str(*it));
      return false;
    }
    return true;
  }


  // The rules (each part of the document).
  void RootArrays();
  void Asset();
  void Extensions();
  // The extensions of the object at `owner` on the objects their specifications extend
  // (validatorExtensions.cpp); called by Extensions() for every extensions object.
  void ExtensionPlacement(const std::string& owner, const json& extensions);
  void Links();               // validatorLinks.cpp
  void Buffers();
  void BufferViews();
  void Accessors();
  void Cameras();
  void Images();
  void TexturesAndSamplers();
  void TextureInfo(const json& owner, const std::string& ptr, const char* key);
  void Materials();
  void Meshes();
  void Nodes();
  void Skins();
  void SkinHierarchy(const json& skin, const std::string& ptr, const json* joints, bool skeleton);
  void Animations();

 private:
  const json& _root;
  std::string _file;
  std::vector<Diagnostic>& _out;
  std::vector<int> _parent;  // per node, its parent (-1: a root); set by Nodes()
};

}  // namespace hdgltf::gltf::validation
