#include "validator.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <functional>
#include <map>
#include <optional>
#include <regex>
#include <set>

namespace hdgltf::gltf {
namespace {

using nlohmann::json;

constexpr double kPi = 3.14159265358979323846;

int ComponentCount(const std::string& type) {
  static const std::map<std::string, int> n = {{"SCALAR", 1}, {"VEC2", 2}, {"VEC3", 3}, {"VEC4", 4},
                                               {"MAT2", 4},   {"MAT3", 9}, {"MAT4", 16}};
  auto it = n.find(type);
  return it == n.end() ? 0 : it->second;
}

int ComponentSize(int componentType) {
  switch (componentType) {
    case 5120: case 5121: return 1;
    case 5122: case 5123: return 2;
    case 5125: case 5126: return 4;
    default: return 0;
  }
}

std::string Str(const json& v) { return v.is_string() ? v.get<std::string>() : v.dump(); }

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
  static const char* KindName(Kind k) {
    switch (k) {
      case Kind::Object: return "object";
      case Kind::Array: return "array";
      case Kind::String: return "string";
      case Kind::Integer: return "integer";
      case Kind::Number: return "number";
      case Kind::Boolean: return "boolean";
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
      Error("TYPE_MISMATCH", ptr + "/" + key, "type mismatch: '" + Str(*it).substr(0, 60) + "' is not a " + KindName(k));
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
  // Arrays of the root that must not be empty when present (schema minItems 1).
  void RootArrays() {
    for (const char* name : {"accessors", "animations", "buffers", "bufferViews", "cameras", "images", "materials", "meshes", "nodes",
                             "samplers", "scenes", "skins", "textures", "extensionsUsed", "extensionsRequired"}) {
      auto it = _root.find(name);
      if (it == _root.end()) continue;
      if (!it->is_array()) Error("TYPE_MISMATCH", std::string("/") + name, std::string("'") + name + "' is not an array");
      else if (it->empty()) Error("EMPTY_ENTITY", std::string("/") + name, "entity cannot be empty");
      else {
        for (std::size_t i = 0; i < it->size(); ++i) {
          const bool strings = std::strncmp(name, "extensions", 10) == 0;
          if (strings ? !(*it)[i].is_string() : !(*it)[i].is_object()) {
            Error("ARRAY_TYPE_MISMATCH", std::string("/") + name + "/" + std::to_string(i),
                  std::string("array element is not ") + (strings ? "a string" : "an object"));
          }
        }
      }
    }
  }

  void Asset() {
    const json* a = Prop(_root, "", "asset", Kind::Object, true);
    if (!a) return;
    const json* v = Prop(*a, "/asset", "version", Kind::String, true);
    static const std::regex pattern(R"(^[0-9]+\.[0-9]+$)");
    auto parse = [](const std::string& s) { return std::make_pair(std::stoi(s.substr(0, s.find('.'))), std::stoi(s.substr(s.find('.') + 1))); };
    if (v && !std::regex_match(v->get<std::string>(), pattern)) {
      Error("PATTERN_MISMATCH", "/asset/version", "value '" + v->get<std::string>() + "' does not match the pattern ^[0-9]+\\.[0-9]+$");
      v = nullptr;
    }
    if (v && parse(v->get<std::string>()).first != 2) {
      Error("UNKNOWN_ASSET_MAJOR_VERSION", "/asset/version", "unknown glTF major asset version: " + v->get<std::string>());
    }
    const json* mv = Prop(*a, "/asset", "minVersion", Kind::String);
    if (mv && !std::regex_match(mv->get<std::string>(), pattern)) {
      Error("PATTERN_MISMATCH", "/asset/minVersion", "value '" + mv->get<std::string>() + "' does not match the pattern ^[0-9]+\\.[0-9]+$");
    } else if (mv && v && parse(mv->get<std::string>()) > parse(v->get<std::string>())) {
      Error("ASSET_MIN_VERSION_GREATER_THAN_VERSION", "/asset/minVersion",
            "asset minVersion '" + mv->get<std::string>() + "' is greater than version '" + v->get<std::string>() + "'");
    }
  }

  // Every "extensions" object of the document names an extension of extensionsUsed.
  void Extensions() {
    std::set<std::string> used;
    if (const json* u = Array("extensionsUsed")) {
      for (std::size_t i = 0; i < u->size(); ++i) {
        if (!(*u)[i].is_string()) continue;
        if (!used.insert((*u)[i].get<std::string>()).second) Error("DUPLICATE_ELEMENTS", "/extensionsUsed/" + std::to_string(i), "duplicate element");
      }
    }
    if (const json* r = Array("extensionsRequired")) {
      for (std::size_t i = 0; i < r->size(); ++i) {
        if ((*r)[i].is_string() && !used.count((*r)[i].get<std::string>())) {
          Error("UNUSED_EXTENSION_REQUIRED", "/extensionsRequired/" + std::to_string(i),
                "unused extension '" + (*r)[i].get<std::string>() + "' cannot be required");
        }
      }
    }
    // Iterative walk (no recursion bounded by the asset).
    std::vector<std::pair<const json*, std::string>> stack{{&_root, ""}};
    while (!stack.empty()) {
      auto [v, ptr] = stack.back();
      stack.pop_back();
      if (v->is_object()) {
        for (auto it = v->begin(); it != v->end(); ++it) {
          const std::string child = ptr + "/" + Escape(it.key());
          if (it.key() == "extensions" && it->is_object()) {
            for (auto e = it->begin(); e != it->end(); ++e) {
              if (!used.count(e.key())) Error("UNDECLARED_EXTENSION", child + "/" + Escape(e.key()), "extension is not declared in extensionsUsed");
            }
          }
          if (it.key() == "extras") continue;  // application data: anything goes
          if (it->is_structured()) stack.push_back({&*it, child});
        }
      } else if (v->is_array()) {
        for (std::size_t i = 0; i < v->size(); ++i) {
          if ((*v)[i].is_structured()) stack.push_back({&(*v)[i], ptr + "/" + std::to_string(i)});
        }
      }
    }
  }
  static std::string Escape(const std::string& key) {
    std::string out;
    for (char c : key) out += c == '~' ? std::string("~0") : c == '/' ? std::string("~1") : std::string(1, c);
    return out;
  }

  void Buffers() {
    const json* a = Array("buffers");
    for (std::size_t i = 0; a && i < a->size(); ++i) {
      const json& b = (*a)[i];
      if (!b.is_object()) continue;
      const std::string ptr = "/buffers/" + std::to_string(i);
      if (!Prop(b, ptr, "byteLength", Kind::Integer, true)) continue;
      Range(b, ptr, "byteLength", 1, 1e18);
      if (const json* uri = Prop(b, ptr, "uri", Kind::String); uri && uri->get<std::string>().rfind("data:", 0) == 0) {
        const std::string u = uri->get<std::string>();
        const std::string mime = u.substr(5, u.find_first_of(";,") - 5);
        if (mime != "application/octet-stream" && mime != "application/gltf-buffer") {
          Error("BUFFER_DATA_URI_MIME_TYPE_INVALID", ptr + "/uri", "data URI media type '" + mime + "' is not application/octet-stream or application/gltf-buffer");
        }
      }
    }
  }

  void BufferViews() {
    const json* a = Array("bufferViews");
    for (std::size_t i = 0; a && i < a->size(); ++i) {
      const json& v = (*a)[i];
      if (!v.is_object()) continue;
      const std::string ptr = "/bufferViews/" + std::to_string(i);
      const bool buffer = RefProp(v, ptr, "buffer", "buffers", true);
      const json* length = Prop(v, ptr, "byteLength", Kind::Integer, true);
      Range(v, ptr, "byteLength", 1, 1e18);
      Range(v, ptr, "byteOffset", 0, 1e18);
      InList<int>(v, ptr, "target", {34962, 34963});
      if (const json* stride = Prop(v, ptr, "byteStride", Kind::Integer)) {
        const double s = stride->get<double>();
        if (s < 4 || s > 252) Error("VALUE_NOT_IN_RANGE", ptr + "/byteStride", "value " + Str(*stride) + " is out of range (4..252)");
        else if (std::fmod(s, 4.0) != 0) Error("VALUE_MULTIPLE_OF", ptr + "/byteStride", "value " + Str(*stride) + " is not a multiple of 4");
        if (length && s > length->get<double>()) {
          Error("BUFFER_VIEW_TOO_BIG_BYTE_STRIDE", ptr + "/byteStride", "byteStride " + Str(*stride) + " is greater than byteLength " + Str(*length));
        }
        if (v.value("target", 0) == 34963) Error("BUFFER_VIEW_INVALID_BYTE_STRIDE", ptr + "/byteStride", "only buffer views with vertex data can have byteStride");
      }
      if (buffer && length) {
        const json* b = Element("buffers", v["buffer"]);
        const double offset = v.value("byteOffset", 0.0);
        if (b && b->contains("byteLength") && (*b)["byteLength"].is_number() && offset + length->get<double>() > (*b)["byteLength"].get<double>()) {
          Error("BUFFER_VIEW_TOO_LONG", ptr, "the buffer view does not fit buffer " + Str(v["buffer"]) + " (byteLength " + Str((*b)["byteLength"]) + ")");
        }
      }
    }
  }

  void Accessors() {
    const json* a = Array("accessors");
    for (std::size_t i = 0; a && i < a->size(); ++i) {
      const json& acc = (*a)[i];
      if (!acc.is_object()) continue;
      const std::string ptr = "/accessors/" + std::to_string(i);
      const json* ct = Prop(acc, ptr, "componentType", Kind::Integer, true);
      const json* count = Prop(acc, ptr, "count", Kind::Integer, true);
      const json* type = Prop(acc, ptr, "type", Kind::String, true);
      InList<int>(acc, ptr, "componentType", {5120, 5121, 5122, 5123, 5125, 5126}, Severity::Error);
      InList<std::string>(acc, ptr, "type", {"SCALAR", "VEC2", "VEC3", "VEC4", "MAT2", "MAT3", "MAT4"}, Severity::Error);
      Range(acc, ptr, "count", 1, 1e18);
      Range(acc, ptr, "byteOffset", 0, 1e18);
      const bool hasView = acc.contains("bufferView") && RefProp(acc, ptr, "bufferView", "bufferViews");
      if (acc.contains("byteOffset") && !acc.contains("bufferView")) {
        Error("UNSATISFIED_DEPENDENCY", ptr + "/byteOffset", "dependency failed: 'bufferView' must be defined");
      }
      const int components = type ? ComponentCount(type->get<std::string>()) : 0;
      const int size = ct ? ComponentSize(ct->get<int>()) : 0;
      if (const json* n = Prop(acc, ptr, "normalized", Kind::Boolean); n && n->get<bool>() && ct && (ct->get<int>() == 5125 || ct->get<int>() == 5126)) {
        Error("ACCESSOR_NORMALIZED_INVALID", ptr + "/normalized", "only (u)byte and (u)short accessors can be normalized");
      }
      for (const char* bound : {"min", "max"}) {
        if (!acc.contains(bound) || !components) continue;
        NumberArray(acc, ptr, bound, {std::size_t(components)});
      }
      if (size && acc.contains("byteOffset") && acc["byteOffset"].is_number_integer() && acc["byteOffset"].get<std::int64_t>() % size != 0) {
        Error("ACCESSOR_OFFSET_ALIGNMENT", ptr + "/byteOffset", "offset " + Str(acc["byteOffset"]) + " is not a multiple of " + std::to_string(size));
      }
      if (hasView && count && components && size) {
        const json* view = Element("bufferViews", acc["bufferView"]);
        if (view && view->contains("byteLength") && (*view)["byteLength"].is_number()) {
          const double element = double(components * size);
          const double stride = view->contains("byteStride") && (*view)["byteStride"].is_number() ? (*view)["byteStride"].get<double>() : element;
          if (stride < element) {
            Error("ACCESSOR_SMALL_BYTESTRIDE", ptr, "the buffer view's byteStride " + FormatNumber(stride) + " is less than the element's " +
                                                    FormatNumber(element) + " bytes");
          }
          const double offset = acc.value("byteOffset", 0.0);
          const double needed = offset + stride * (count->get<double>() - 1) + element;
          if (needed > (*view)["byteLength"].get<double>()) {
            Error("ACCESSOR_TOO_LONG", ptr, "the accessor (offset " + FormatNumber(offset) + ", length " + FormatNumber(needed - offset) +
                                            ") does not fit buffer view " + Str(acc["bufferView"]) + " of length " + Str((*view)["byteLength"]));
          }
        }
      }
      if (const json* sparse = Prop(acc, ptr, "sparse", Kind::Object)) {
        const std::string sp = ptr + "/sparse";
        const json* sc = Prop(*sparse, sp, "count", Kind::Integer, true);
        if (sc && count && sc->get<double>() > count->get<double>()) {
          Error("ACCESSOR_SPARSE_COUNT_OUT_OF_RANGE", sp + "/count", "the sparse accessor overrides more elements (" + Str(*sc) + ") than the accessor has (" + Str(*count) + ")");
        }
        Range(*sparse, sp, "count", 1, 1e18);
        if (const json* ix = Prop(*sparse, sp, "indices", Kind::Object, true)) {
          RefProp(*ix, sp + "/indices", "bufferView", "bufferViews", true);
          Prop(*ix, sp + "/indices", "componentType", Kind::Integer, true);
          InList<int>(*ix, sp + "/indices", "componentType", {5121, 5123, 5125}, Severity::Error);
        }
        if (const json* vals = Prop(*sparse, sp, "values", Kind::Object, true)) RefProp(*vals, sp + "/values", "bufferView", "bufferViews", true);
      }
    }
  }
  static std::string FormatNumber(double v) {
    json j = v == std::floor(v) && std::abs(v) < 1e15 ? json(std::int64_t(v)) : json(v);
    return j.dump();
  }

  void Cameras() {
    const json* a = Array("cameras");
    for (std::size_t i = 0; a && i < a->size(); ++i) {
      const json& c = (*a)[i];
      if (!c.is_object()) continue;
      const std::string ptr = "/cameras/" + std::to_string(i);
      const json* type = Prop(c, ptr, "type", Kind::String, true);
      InList<std::string>(c, ptr, "type", {"perspective", "orthographic"}, Severity::Error);
      const bool persp = c.contains("perspective"), ortho = c.contains("orthographic");
      if (persp == ortho) Error("ONE_OF_MISMATCH", ptr, "exactly one of 'perspective', 'orthographic' must be defined");
      if (type && type->get<std::string>() == "perspective" && !persp) Error("UNDEFINED_PROPERTY", ptr, "property 'perspective' must be defined");
      if (type && type->get<std::string>() == "orthographic" && !ortho) Error("UNDEFINED_PROPERTY", ptr, "property 'orthographic' must be defined");
      if (const json* p = persp ? Prop(c, ptr, "perspective", Kind::Object) : nullptr) {
        const std::string pp = ptr + "/perspective";
        Prop(*p, pp, "yfov", Kind::Number, true);
        Prop(*p, pp, "znear", Kind::Number, true);
        Range(*p, pp, "yfov", 0, 1e300, true);
        Range(*p, pp, "znear", 0, 1e300, true);
        Range(*p, pp, "zfar", 0, 1e300, true);
        Range(*p, pp, "aspectRatio", 0, 1e300, true);
        if (p->contains("yfov") && (*p)["yfov"].is_number() && (*p)["yfov"].get<double>() >= kPi) {
          Add("CAMERA_YFOV_GEQUAL_PI", Severity::Warning, pp + "/yfov", "yfov should be less than pi");
        }
        if (p->contains("zfar") && p->contains("znear") && (*p)["zfar"].is_number() && (*p)["znear"].is_number() &&
            (*p)["zfar"].get<double>() <= (*p)["znear"].get<double>()) {
          Error("CAMERA_ZFAR_LEQUAL_ZNEAR", pp + "/zfar", "zfar must be greater than znear");
        }
      }
      if (const json* o = ortho ? Prop(c, ptr, "orthographic", Kind::Object) : nullptr) {
        const std::string op = ptr + "/orthographic";
        for (const char* k : {"xmag", "ymag", "zfar", "znear"}) Prop(*o, op, k, Kind::Number, true);
        for (const char* k : {"xmag", "ymag"}) {
          if (!o->contains(k) || !(*o)[k].is_number()) continue;
          if ((*o)[k].get<double>() == 0) Error("CAMERA_XMAG_YMAG_ZERO", op + "/" + k, "xmag and ymag must not be zero");
          else if ((*o)[k].get<double>() < 0) Add("CAMERA_XMAG_YMAG_NEGATIVE", Severity::Warning, op + "/" + k, "xmag and ymag should not be negative");
        }
        Range(*o, op, "znear", 0, 1e300);
        if (o->contains("zfar") && o->contains("znear") && (*o)["zfar"].is_number() && (*o)["znear"].is_number() &&
            (*o)["zfar"].get<double>() <= (*o)["znear"].get<double>()) {
          Error("CAMERA_ZFAR_LEQUAL_ZNEAR", op + "/zfar", "zfar must be greater than znear");
        }
      }
    }
  }

  void Images() {
    const json* a = Array("images");
    for (std::size_t i = 0; a && i < a->size(); ++i) {
      const json& img = (*a)[i];
      if (!img.is_object()) continue;
      const std::string ptr = "/images/" + std::to_string(i);
      const bool uri = img.contains("uri"), view = img.contains("bufferView");
      if (uri == view) Error("ONE_OF_MISMATCH", ptr, "exactly one of 'uri', 'bufferView' must be defined");
      if (view) {
        RefProp(img, ptr, "bufferView", "bufferViews");
        if (!img.contains("mimeType")) Error("UNSATISFIED_DEPENDENCY", ptr, "dependency failed: 'mimeType' must be defined");
        if (const json* v = Element("bufferViews", img["bufferView"]); v && v->contains("byteStride")) {
          Error("IMAGE_BUFFER_VIEW_WITH_BYTESTRIDE", ptr + "/bufferView", "byteStride must not be defined for buffer views of image data");
        }
      }
      Prop(img, ptr, "uri", Kind::String);
      InList<std::string>(img, ptr, "mimeType", {"image/jpeg", "image/png", "image/webp", "image/ktx2"});
    }
  }

  void TexturesAndSamplers() {
    const json* t = Array("textures");
    for (std::size_t i = 0; t && i < t->size(); ++i) {
      if (!(*t)[i].is_object()) continue;
      const std::string ptr = "/textures/" + std::to_string(i);
      if ((*t)[i].contains("sampler")) RefProp((*t)[i], ptr, "sampler", "samplers");
      if ((*t)[i].contains("source")) RefProp((*t)[i], ptr, "source", "images");
    }
    const json* s = Array("samplers");
    for (std::size_t i = 0; s && i < s->size(); ++i) {
      if (!(*s)[i].is_object()) continue;
      const std::string ptr = "/samplers/" + std::to_string(i);
      InList<int>((*s)[i], ptr, "magFilter", {9728, 9729});
      InList<int>((*s)[i], ptr, "minFilter", {9728, 9729, 9984, 9985, 9986, 9987});
      InList<int>((*s)[i], ptr, "wrapS", {33071, 33648, 10497});
      InList<int>((*s)[i], ptr, "wrapT", {33071, 33648, 10497});
    }
  }

  // A textureInfo: its index and texCoord.
  void TextureInfo(const json& owner, const std::string& ptr, const char* key) {
    const json* info = Prop(owner, ptr, key, Kind::Object);
    if (!info) return;
    const std::string ip = ptr + "/" + key;
    RefProp(*info, ip, "index", "textures", true);
    Range(*info, ip, "texCoord", 0, 1e9);
  }
  void Materials() {
    const json* a = Array("materials");
    for (std::size_t i = 0; a && i < a->size(); ++i) {
      const json& m = (*a)[i];
      if (!m.is_object()) continue;
      const std::string ptr = "/materials/" + std::to_string(i);
      if (const json* pbr = Prop(m, ptr, "pbrMetallicRoughness", Kind::Object)) {
        const std::string pp = ptr + "/pbrMetallicRoughness";
        if (const json* f = NumberArray(*pbr, pp, "baseColorFactor", {4})) {
          for (std::size_t c = 0; c < 4; ++c) {
            if ((*f)[c].get<double>() < 0 || (*f)[c].get<double>() > 1) Error("VALUE_NOT_IN_RANGE", pp + "/baseColorFactor/" + std::to_string(c), "value " + Str((*f)[c]) + " is out of range");
          }
        }
        Range(*pbr, pp, "metallicFactor", 0, 1);
        Range(*pbr, pp, "roughnessFactor", 0, 1);
        TextureInfo(*pbr, pp, "baseColorTexture");
        TextureInfo(*pbr, pp, "metallicRoughnessTexture");
      }
      TextureInfo(m, ptr, "normalTexture");
      TextureInfo(m, ptr, "occlusionTexture");
      TextureInfo(m, ptr, "emissiveTexture");
      if (const json* occ = Prop(m, ptr, "occlusionTexture", Kind::Object)) Range(*occ, ptr + "/occlusionTexture", "strength", 0, 1);
      if (const json* e = NumberArray(m, ptr, "emissiveFactor", {3})) {
        for (std::size_t c = 0; c < 3; ++c) {
          if ((*e)[c].get<double>() < 0 || (*e)[c].get<double>() > 1) Error("VALUE_NOT_IN_RANGE", ptr + "/emissiveFactor/" + std::to_string(c), "value " + Str((*e)[c]) + " is out of range");
        }
      }
      InList<std::string>(m, ptr, "alphaMode", {"OPAQUE", "MASK", "BLEND"});
      Range(m, ptr, "alphaCutoff", 0, 1e300);
      Prop(m, ptr, "doubleSided", Kind::Boolean);
      if (m.contains("alphaCutoff") && m.value("alphaMode", std::string("OPAQUE")) != "MASK") {
        Add("MATERIAL_ALPHA_CUTOFF_INVALID_MODE", Severity::Warning, ptr + "/alphaCutoff", "alphaCutoff is supported only for the MASK alpha mode");
      }
    }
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

  void Meshes() {
    const json* a = Array("meshes");
    static const std::regex semantic(R"(^(POSITION|NORMAL|TANGENT|(TEXCOORD|COLOR|JOINTS|WEIGHTS)_(0|[1-9][0-9]*)|_.*)$)");
    for (std::size_t i = 0; a && i < a->size(); ++i) {
      const json& mesh = (*a)[i];
      if (!mesh.is_object()) continue;
      const std::string ptr = "/meshes/" + std::to_string(i);
      const json* prims = Prop(mesh, ptr, "primitives", Kind::Array, true);
      if (!prims) continue;
      if (prims->empty()) Error("EMPTY_ENTITY", ptr + "/primitives", "entity cannot be empty");
      std::optional<std::size_t> targets;
      for (std::size_t p = 0; p < prims->size(); ++p) {
        const json& prim = (*prims)[p];
        const std::string pp = ptr + "/primitives/" + std::to_string(p);
        if (!prim.is_object()) continue;
        const json* attrs = Prop(prim, pp, "attributes", Kind::Object, true);
        InList<int>(prim, pp, "mode", {0, 1, 2, 3, 4, 5, 6}, Severity::Error);
        if (prim.contains("indices") && RefProp(prim, pp, "indices", "accessors")) {
          if (const json* ix = Element("accessors", prim["indices"])) {
            const int ct = ix->value("componentType", 0);
            if (ix->value("type", std::string()) != "SCALAR" || (ct != 5121 && ct != 5123 && ct != 5125)) {
              Error("MESH_PRIMITIVE_INDICES_ACCESSOR_INVALID_FORMAT", pp + "/indices", "indices must be SCALAR of UNSIGNED_BYTE, UNSIGNED_SHORT or UNSIGNED_INT");
            }
          }
        }
        if (prim.contains("material")) RefProp(prim, pp, "material", "materials");
        if (!attrs) continue;
        if (attrs->empty()) Error("EMPTY_ENTITY", pp + "/attributes", "entity cannot be empty");
        std::optional<double> count;
        std::set<int> texcoords;
        int joints = 0, weights = 0;
        for (auto it = attrs->begin(); it != attrs->end(); ++it) {
          const std::string ap = pp + "/attributes/" + Escape(it.key());
          if (!std::regex_match(it.key(), semantic)) {
            Error("MESH_PRIMITIVE_INVALID_ATTRIBUTE", ap, "invalid attribute name '" + it.key() + "'");
            continue;
          }
          if (it.key().rfind("TEXCOORD_", 0) == 0) texcoords.insert(std::stoi(it.key().substr(9)));
          joints += it.key().rfind("JOINTS_", 0) == 0;
          weights += it.key().rfind("WEIGHTS_", 0) == 0;
          if (!Ref(*it, ap, "accessors")) continue;
          const json* acc = Element("accessors", *it);
          if (!acc) continue;
          if (it.key() == "POSITION" && (!acc->contains("min") || !acc->contains("max"))) {
            Error("MESH_PRIMITIVE_POSITION_ACCESSOR_WITHOUT_BOUNDS", ap, "accessor.min and accessor.max must be defined for a POSITION accessor");
          }
          if (acc->contains("count") && (*acc)["count"].is_number()) {
            if (count && *count != (*acc)["count"].get<double>()) {
              Error("MESH_PRIMITIVE_UNEQUAL_ACCESSOR_COUNT", ap, "all accessors of the same primitive must have the same count");
            }
            count = (*acc)["count"].get<double>();
          }
        }
        if (joints != weights) Error("MESH_PRIMITIVE_JOINTS_WEIGHTS_MISMATCH", pp + "/attributes", "the numbers of JOINTS and WEIGHTS sets differ");
        if (attrs->contains("TANGENT") && !attrs->contains("NORMAL")) {
          Add("MESH_PRIMITIVE_TANGENT_WITHOUT_NORMAL", Severity::Warning, pp + "/attributes", "TANGENT without NORMAL");
        }
        if (!attrs->contains("POSITION")) Add("MESH_PRIMITIVE_NO_POSITION", Severity::Warning, pp + "/attributes", "no POSITION attribute");
        if (prim.contains("material")) {
          if (const json* m = Element("materials", prim["material"])) {
            for (int set : TexCoordsOf(*m)) {
              if (!texcoords.count(set)) {
                Error("MESH_PRIMITIVE_TOO_FEW_TEXCOORDS", pp + "/material", "the material reads TEXCOORD_" + std::to_string(set) + ", which the primitive lacks");
              }
            }
          }
        }
        if (const json* t = Prop(prim, pp, "targets", Kind::Array)) {
          if (t->empty()) Error("EMPTY_ENTITY", pp + "/targets", "entity cannot be empty");
          for (std::size_t k = 0; k < t->size(); ++k) {
            if (!(*t)[k].is_object()) continue;
            for (auto it = (*t)[k].begin(); it != (*t)[k].end(); ++it) {
              const std::string tp = pp + "/targets/" + std::to_string(k) + "/" + Escape(it.key());
              if (!attrs->contains(it.key())) Error("MESH_PRIMITIVE_MORPH_TARGET_NO_BASE_ACCESSOR", tp, "the primitive does not define this attribute");
              Ref(*it, tp, "accessors");
            }
          }
          if (targets && *targets != t->size()) Error("MESH_PRIMITIVES_UNEQUAL_TARGETS_COUNT", pp + "/targets", "all primitives must have the same number of morph targets");
          targets = t->size();
        } else {
          if (targets && *targets != 0) Error("MESH_PRIMITIVES_UNEQUAL_TARGETS_COUNT", pp, "all primitives must have the same number of morph targets");
          targets = 0;
        }
      }
      if (const json* w = Prop(mesh, ptr, "weights", Kind::Array); w && targets && w->size() != *targets) {
        Error("MESH_INVALID_WEIGHTS_COUNT", ptr + "/weights", "the weights array has " + std::to_string(w->size()) + " entries, the mesh " +
                                                               std::to_string(*targets) + " morph targets");
      }
    }
  }

  std::size_t MorphTargetsOf(const json& mesh) const {
    auto prims = mesh.find("primitives");
    if (prims == mesh.end() || !prims->is_array() || prims->empty() || !(*prims)[0].is_object()) return 0;
    auto t = (*prims)[0].find("targets");
    return t != (*prims)[0].end() && t->is_array() ? t->size() : 0;
  }

  void Nodes() {
    const json* a = Array("nodes");
    std::vector<int> parent(a ? a->size() : 0, -1);
    for (std::size_t i = 0; a && i < a->size(); ++i) {
      const json& n = (*a)[i];
      if (!n.is_object()) continue;
      const std::string ptr = "/nodes/" + std::to_string(i);
      if (n.contains("mesh")) RefProp(n, ptr, "mesh", "meshes");
      if (n.contains("camera")) RefProp(n, ptr, "camera", "cameras");
      if (n.contains("skin")) RefProp(n, ptr, "skin", "skins");
      const json* matrix = NumberArray(n, ptr, "matrix", {16});
      NumberArray(n, ptr, "translation", {3});
      NumberArray(n, ptr, "scale", {3});
      if (const json* r = NumberArray(n, ptr, "rotation", {4})) {
        double len = 0;
        for (const json& c : *r) len += c.get<double>() * c.get<double>();
        if (std::abs(std::sqrt(len) - 1.0) > 6e-4) Error("ROTATION_NON_UNIT", ptr + "/rotation", "the rotation quaternion must be normalized");
      }
      if (matrix && (n.contains("translation") || n.contains("rotation") || n.contains("scale"))) {
        Error("NODE_MATRIX_TRS", ptr, "a node can have either a matrix or translation/rotation/scale");
      }
      if (const json* children = Prop(n, ptr, "children", Kind::Array)) {
        if (children->empty()) Error("EMPTY_ENTITY", ptr + "/children", "entity cannot be empty");
        std::set<std::int64_t> seen;
        for (std::size_t c = 0; c < children->size(); ++c) {
          const std::string cp = ptr + "/children/" + std::to_string(c);
          if (!Ref((*children)[c], cp, "nodes")) continue;
          const auto child = (*children)[c].get<std::int64_t>();
          if (!seen.insert(child).second) {
            Error("DUPLICATE_ELEMENTS", cp, "duplicate element");
            continue;
          }
          if (parent[std::size_t(child)] >= 0) Error("NODE_PARENT_OVERRIDE", cp, "value overrides the parent of node " + std::to_string(child));
          else parent[std::size_t(child)] = int(i);
        }
      }
      if (n.contains("weights") && n.contains("mesh")) {
        if (const json* mesh = Element("meshes", n["mesh"]); mesh && n["weights"].is_array() && n["weights"].size() != MorphTargetsOf(*mesh)) {
          Error("NODE_WEIGHTS_INVALID", ptr + "/weights", "the weights array does not match the mesh's " + std::to_string(MorphTargetsOf(*mesh)) + " morph targets");
        }
      }
    }
    // Loops: follow each node's parents (iteratively; the parent links form a forest unless
    // the children lists make a cycle).
    std::vector<int> state(parent.size(), 0);  // 0 unvisited, 1 on the current path, 2 done
    for (std::size_t start = 0; start < parent.size(); ++start) {
      std::vector<std::size_t> path;
      std::size_t n = start;
      while (true) {
        if (state[n] == 2) break;
        if (state[n] == 1) {
          Error("NODE_LOOP", "/nodes/" + std::to_string(n), "the node is part of a node loop");
          break;
        }
        state[n] = 1;
        path.push_back(n);
        if (parent[n] < 0) break;
        n = std::size_t(parent[n]);
      }
      for (std::size_t p : path) state[p] = 2;
    }
    const json* scenes = Array("scenes");
    for (std::size_t s = 0; scenes && s < scenes->size(); ++s) {
      const std::string sp = "/scenes/" + std::to_string(s);
      if (!(*scenes)[s].is_object()) continue;
      const json* nodes = Prop((*scenes)[s], sp, "nodes", Kind::Array);
      if (!nodes) continue;
      if (nodes->empty()) Error("EMPTY_ENTITY", sp + "/nodes", "entity cannot be empty");
      std::set<std::int64_t> seen;
      for (std::size_t k = 0; k < nodes->size(); ++k) {
        const std::string np = sp + "/nodes/" + std::to_string(k);
        if (!Ref((*nodes)[k], np, "nodes")) continue;
        const auto node = (*nodes)[k].get<std::int64_t>();
        if (!seen.insert(node).second) Error("DUPLICATE_ELEMENTS", np, "duplicate element");
        else if (parent[std::size_t(node)] >= 0) Error("SCENE_NON_ROOT_NODE", np, "node " + std::to_string(node) + " is not a root node");
      }
    }
    if (_root.contains("scene")) RefProp(_root, "", "scene", "scenes");
  }

  void Skins() {
    const json* a = Array("skins");
    for (std::size_t i = 0; a && i < a->size(); ++i) {
      const json& s = (*a)[i];
      if (!s.is_object()) continue;
      const std::string ptr = "/skins/" + std::to_string(i);
      const json* joints = Prop(s, ptr, "joints", Kind::Array, true);
      if (joints && joints->empty()) Error("EMPTY_ENTITY", ptr + "/joints", "entity cannot be empty");
      for (std::size_t j = 0; joints && j < joints->size(); ++j) Ref((*joints)[j], ptr + "/joints/" + std::to_string(j), "nodes");
      if (s.contains("skeleton")) RefProp(s, ptr, "skeleton", "nodes");
      if (s.contains("inverseBindMatrices") && RefProp(s, ptr, "inverseBindMatrices", "accessors")) {
        const json* ibm = Element("accessors", s["inverseBindMatrices"]);
        if (ibm && (ibm->value("type", std::string()) != "MAT4" || ibm->value("componentType", 0) != 5126)) {
          Error("SKIN_IBM_INVALID_FORMAT", ptr + "/inverseBindMatrices", "inverse bind matrices must be MAT4 of FLOAT");
        }
        if (ibm && joints && ibm->value("count", 0.0) < double(joints->size())) {
          Error("INVALID_IBM_ACCESSOR_COUNT", ptr + "/inverseBindMatrices", "the accessor must have at least " + std::to_string(joints->size()) + " elements");
        }
      }
    }
  }

  void Animations() {
    const json* a = Array("animations");
    for (std::size_t i = 0; a && i < a->size(); ++i) {
      const json& anim = (*a)[i];
      if (!anim.is_object()) continue;
      const std::string ptr = "/animations/" + std::to_string(i);
      const json* channels = Prop(anim, ptr, "channels", Kind::Array, true);
      const json* samplers = Prop(anim, ptr, "samplers", Kind::Array, true);
      if (channels && channels->empty()) Error("EMPTY_ENTITY", ptr + "/channels", "entity cannot be empty");
      if (samplers && samplers->empty()) Error("EMPTY_ENTITY", ptr + "/samplers", "entity cannot be empty");
      for (std::size_t s = 0; samplers && s < samplers->size(); ++s) {
        const json& smp = (*samplers)[s];
        if (!smp.is_object()) continue;
        const std::string sp = ptr + "/samplers/" + std::to_string(s);
        InList<std::string>(smp, sp, "interpolation", {"LINEAR", "STEP", "CUBICSPLINE"});
        if (RefProp(smp, sp, "input", "accessors", true)) {
          const json* in = Element("accessors", smp["input"]);
          if (in && (!in->contains("min") || !in->contains("max"))) {
            Error("ANIMATION_SAMPLER_INPUT_ACCESSOR_WITHOUT_BOUNDS", sp + "/input", "accessor.min and accessor.max must be defined for an animation input");
          }
          if (in && (in->value("type", std::string()) != "SCALAR" || in->value("componentType", 0) != 5126)) {
            Error("ANIMATION_SAMPLER_INPUT_ACCESSOR_INVALID_FORMAT", sp + "/input", "an animation input must be SCALAR of FLOAT");
          }
        }
        RefProp(smp, sp, "output", "accessors", true);
      }
      std::set<std::pair<std::int64_t, std::string>> targets;
      for (std::size_t c = 0; channels && c < channels->size(); ++c) {
        const json& ch = (*channels)[c];
        if (!ch.is_object()) continue;
        const std::string cp = ptr + "/channels/" + std::to_string(c);
        const bool sampler = RefPropLocal(ch, cp, "sampler", samplers);
        const json* target = Prop(ch, cp, "target", Kind::Object, true);
        if (!target) continue;
        const std::string tp = cp + "/target";
        const json* path = Prop(*target, tp, "path", Kind::String, true);
        InList<std::string>(*target, tp, "path", {"translation", "rotation", "scale", "weights"});
        if (!target->contains("node") || !RefProp(*target, tp, "node", "nodes") || !path) continue;
        const auto nodeIndex = (*target)["node"].get<std::int64_t>();
        const std::string p = path->get<std::string>();
        // Other paths (KHR_animation_pointer's "pointer") are the extension's to check.
        if (p != "translation" && p != "rotation" && p != "scale" && p != "weights") continue;
        if (!targets.insert({nodeIndex, p}).second) Error("ANIMATION_DUPLICATE_TARGETS", tp, "the channel has the same target as another");
        const json* node = Element("nodes", (*target)["node"]);
        if (!node) continue;
        if (p != "weights" && node->contains("matrix")) {
          Error("ANIMATION_CHANNEL_TARGET_NODE_MATRIX", tp + "/path", "a channel cannot target TRS properties of a node with a matrix");
        }
        std::size_t morphs = 0;
        if (p == "weights") {
          const json* mesh = node->contains("mesh") ? Element("meshes", (*node)["mesh"]) : nullptr;
          morphs = mesh ? MorphTargetsOf(*mesh) : 0;
          if (!morphs) Error("ANIMATION_CHANNEL_TARGET_NODE_WEIGHTS_NO_MORPHS", tp + "/path", "weights are targeted but the mesh has no morph targets");
        }
        if (!sampler) continue;
        const json& smp = (*samplers)[std::size_t(ch["sampler"].get<std::int64_t>())];
        const json* in = smp.is_object() && smp.contains("input") ? Element("accessors", smp["input"]) : nullptr;
        const json* out = smp.is_object() && smp.contains("output") ? Element("accessors", smp["output"]) : nullptr;
        if (!in || !out || !in->contains("count") || !out->contains("count")) continue;
        const bool cubic = smp.value("interpolation", std::string("LINEAR")) == "CUBICSPLINE";
        const double expected = in->value("count", 0.0) * (cubic ? 3 : 1) * double(p == "weights" ? std::max<std::size_t>(morphs, 1) : 1);
        if (out->value("count", 0.0) != expected) {
          Error("ANIMATION_SAMPLER_OUTPUT_ACCESSOR_INVALID_COUNT", cp + "/sampler", "the output accessor has " + Str((*out)["count"]) +
                                                                                    " elements, " + FormatNumber(expected) + " expected");
        }
        const std::string type = out->value("type", std::string());
        const bool okFormat = p == "rotation" ? type == "VEC4" : p == "weights" ? type == "SCALAR" : type == "VEC3";
        if (!okFormat) Error("ANIMATION_SAMPLER_OUTPUT_ACCESSOR_INVALID_FORMAT", cp + "/sampler", "output type " + type + " does not fit path " + p);
      }
    }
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

 private:
  const json& _root;
  std::string _file;
  std::vector<Diagnostic>& _out;
};

}  // namespace

std::vector<Diagnostic> ValidateDocument(const json& gltf, const std::string& file) {
  std::vector<Diagnostic> out;
  Checker c(gltf, file, out);
  if (!gltf.is_object()) {
    c.Error("INVALID_JSON", "", "the document is not a JSON object");
    return out;
  }
  c.RootArrays();
  c.Asset();
  c.Extensions();
  c.Buffers();
  c.BufferViews();
  c.Accessors();
  c.Cameras();
  c.Images();
  c.TexturesAndSamplers();
  c.Materials();
  c.Meshes();
  c.Nodes();
  c.Skins();
  c.Animations();
  return out;
}

void ValidateData(const json& gltf, const std::vector<const std::vector<unsigned char>*>& buffers, const std::string& file,
                  std::vector<Diagnostic>& out) {
  Checker c(gltf, file, out);
  const json* accessors = c.Array("accessors");
  if (!accessors) return;
  // Reads accessor `i`'s float components (FLOAT, or normalized integers); false when its
  // data is not at hand (no view, sparse, short buffer).
  auto read = [&](std::size_t i, std::vector<double>& values, int& components) {
    const json& a = (*accessors)[i];
    if (!a.is_object() || a.contains("sparse") || !a.contains("bufferView") || !a["bufferView"].is_number_integer()) return false;
    components = ComponentCount(a.value("type", std::string()));
    const int ct = a.value("componentType", 0), size = ComponentSize(ct);
    const bool normalized = a.value("normalized", false);
    if (!components || !size || (ct != 5126 && !normalized)) return false;
    const json* view = c.Element("bufferViews", a["bufferView"]);
    if (!view || !view->contains("buffer") || !(*view)["buffer"].is_number_integer()) return false;
    const auto b = (*view)["buffer"].get<std::int64_t>();
    if (b < 0 || std::size_t(b) >= buffers.size() || !buffers[std::size_t(b)]) return false;
    const auto& bytes = *buffers[std::size_t(b)];
    const std::uint64_t count = a.value("count", std::uint64_t(0));
    const std::uint64_t element = std::uint64_t(components) * std::uint64_t(size);
    const std::uint64_t stride = view->value("byteStride", element);
    const std::uint64_t start = view->value("byteOffset", std::uint64_t(0)) + a.value("byteOffset", std::uint64_t(0));
    if (count == 0 || count > (std::uint64_t(1) << 26) || stride < element) return false;
    if (start + stride * (count - 1) + element > bytes.size() ||
        a.value("byteOffset", std::uint64_t(0)) + stride * (count - 1) + element > view->value("byteLength", std::uint64_t(0))) {
      return false;
    }
    values.resize(std::size_t(count * std::uint64_t(components)));
    for (std::uint64_t e = 0; e < count; ++e) {
      for (int k = 0; k < components; ++k) {
        const unsigned char* p = bytes.data() + start + e * stride + std::uint64_t(k * size);
        double v = 0;
        switch (ct) {
          case 5126: { float f; std::memcpy(&f, p, 4); v = f; break; }
          case 5120: { std::int8_t x; std::memcpy(&x, p, 1); v = std::max(double(x) / 127.0, -1.0); break; }
          case 5121: v = double(*p) / 255.0; break;
          case 5122: { std::int16_t x; std::memcpy(&x, p, 2); v = std::max(double(x) / 32767.0, -1.0); break; }
          case 5123: { std::uint16_t x; std::memcpy(&x, p, 2); v = double(x) / 65535.0; break; }
          default: return false;
        }
        values[std::size_t(e) * std::size_t(components) + std::size_t(k)] = v;
      }
    }
    return true;
  };
  std::set<std::size_t> animationInputs, rotationOutputs;
  if (const json* anims = c.Array("animations")) {
    for (const json& anim : *anims) {
      if (!anim.is_object() || !anim.contains("samplers") || !anim["samplers"].is_array()) continue;
      for (const json& s : anim["samplers"]) {
        if (s.is_object() && s.contains("input") && s["input"].is_number_unsigned()) animationInputs.insert(s["input"].get<std::size_t>());
      }
      if (!anim.contains("channels") || !anim["channels"].is_array()) continue;
      for (const json& ch : anim["channels"]) {
        if (!ch.is_object() || !ch.contains("target") || !ch["target"].is_object() || ch["target"].value("path", std::string()) != "rotation") continue;
        const auto si = ch.value("sampler", std::int64_t(-1));
        if (si < 0 || std::size_t(si) >= anim["samplers"].size() || !anim["samplers"][std::size_t(si)].is_object()) continue;
        const json& s = anim["samplers"][std::size_t(si)];
        if (s.value("interpolation", std::string("LINEAR")) != "CUBICSPLINE" && s.contains("output") && s["output"].is_number_unsigned()) {
          rotationOutputs.insert(s["output"].get<std::size_t>());
        }
      }
    }
  }
  for (std::size_t i = 0; i < accessors->size(); ++i) {
    std::vector<double> v;
    int n = 0;
    if (!read(i, v, n)) continue;
    const json& a = (*accessors)[i];
    const std::string ptr = "/accessors/" + std::to_string(i);
    bool finite = true;
    for (std::size_t k = 0; k < v.size() && finite; ++k) {
      if (!std::isfinite(v[k])) {
        c.Error("ACCESSOR_INVALID_FLOAT", ptr, "accessor element at index " + std::to_string(k) + " is not finite");
        finite = false;
      }
    }
    if (!finite) continue;
    // min/max: compared as the data's float values (the bounds are written in the same type).
    for (int bound = 0; bound < 2; ++bound) {
      const char* key = bound ? "max" : "min";
      if (!a.contains(key) || !a[key].is_array() || int(a[key].size()) != n) continue;
      for (int k = 0; k < n; ++k) {
        if (!a[key][std::size_t(k)].is_number()) continue;
        double actual = bound ? -INFINITY : INFINITY;
        for (std::size_t e = std::size_t(k); e < v.size(); e += std::size_t(n)) actual = bound ? std::max(actual, v[e]) : std::min(actual, v[e]);
        const double declared = a[key][std::size_t(k)].get<double>();
        if (float(declared) != float(actual) && std::abs(declared - actual) > 1e-6 * std::max(1.0, std::abs(actual))) {
          c.Error(bound ? "ACCESSOR_MAX_MISMATCH" : "ACCESSOR_MIN_MISMATCH", ptr + "/" + key + "/" + std::to_string(k),
                  std::string("declared ") + key + " " + a[key][std::size_t(k)].dump() + " does not match the data's " + Checker::FormatNumber(actual));
        }
      }
    }
    if (animationInputs.count(i) && n == 1) {
      for (std::size_t e = 0; e < v.size(); ++e) {
        if (v[e] < 0) {
          c.Error("ACCESSOR_ANIMATION_INPUT_NEGATIVE", ptr, "animation input element " + std::to_string(e) + " is negative");
          break;
        }
        if (e > 0 && v[e] <= v[e - 1]) {
          c.Error("ACCESSOR_ANIMATION_INPUT_NON_INCREASING", ptr, "animation input element " + std::to_string(e) + " is not greater than the previous");
          break;
        }
      }
    }
    if (rotationOutputs.count(i) && n == 4) {
      for (std::size_t e = 0; e + 3 < v.size(); e += 4) {
        const double len = std::sqrt(v[e] * v[e] + v[e + 1] * v[e + 1] + v[e + 2] * v[e + 2] + v[e + 3] * v[e + 3]);
        if (std::abs(len - 1.0) > 6e-4) {
          c.Error("ACCESSOR_ANIMATION_SAMPLER_OUTPUT_NON_NORMALIZED_QUATERNION", ptr, "rotation output " + std::to_string(e / 4) + " is not of unit length");
          break;
        }
      }
    }
  }
}

}  // namespace hdgltf::gltf
