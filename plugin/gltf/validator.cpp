#include "validator.h"

#include <regex>

#include "validatorChecker.h"

// Document rules: the root's arrays, asset, extensions, buffers, buffer views, accessors,
// cameras, images, textures and samplers, materials; and ValidateDocument.
namespace hdgltf::gltf {
namespace validation {

// Arrays of the root that must not be empty when present (schema minItems 1).
void Checker::RootArrays() {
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

void Checker::Asset() {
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

// Every "extensions" object of the document names an extension of extensionsUsed, on an
// object that extension extends.
void Checker::Extensions() {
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
          ExtensionPlacement(ptr, *it);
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

void Checker::Buffers() {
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

void Checker::BufferViews() {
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

void Checker::Accessors() {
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

void Checker::Cameras() {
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

void Checker::Images() {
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

void Checker::TexturesAndSamplers() {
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
void Checker::TextureInfo(const json& owner, const std::string& ptr, const char* key) {
  const json* info = Prop(owner, ptr, key, Kind::Object);
  if (!info) return;
  const std::string ip = ptr + "/" + key;
  RefProp(*info, ip, "index", "textures", true);
  Range(*info, ip, "texCoord", 0, 1e9);
}
void Checker::Materials() {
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


}  // namespace validation

std::vector<Diagnostic> ValidateDocument(const nlohmann::json& gltf, const std::string& file) {
  std::vector<Diagnostic> out;
  validation::Checker c(gltf, file, out);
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
  c.Links();
  return out;
}

}  // namespace hdgltf::gltf
