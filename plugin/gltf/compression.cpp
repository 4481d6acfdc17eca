#include "compression.h"

#include <algorithm>
#include <cstring>
#include <map>
#include <memory>

#include <draco/compression/decode.h>
#include <meshoptimizer.h>

namespace hdgltf::gltf {
namespace {

using json = nlohmann::json;

constexpr const char* kDraco = "KHR_draco_mesh_compression";
constexpr const char* kMeshoptExt = "EXT_meshopt_compression";
constexpr const char* kMeshoptKhr = "KHR_meshopt_compression";
constexpr std::uint64_t kMaxTotalDecoded = std::uint64_t(2) << 30;  // 2 GiB per asset

bool ListContains(const json& j, const char* key, const char* name) {
  auto it = j.find(key);
  if (it == j.end() || !it->is_array()) return false;
  return std::any_of(it->begin(), it->end(), [&](const json& e) { return e.is_string() && e.get<std::string>() == name; });
}

std::int64_t IntAt(const json& obj, const char* key, std::int64_t fallback) {
  auto it = obj.find(key);
  if (it == obj.end() || !it->is_number_integer()) return fallback;
  return it->get<std::int64_t>();
}

std::string Base64Decode(const std::string& in, bool& ok) {
  auto value = [](char c) -> int {
    if (c >= 'A' && c <= 'Z') return c - 'A';
    if (c >= 'a' && c <= 'z') return c - 'a' + 26;
    if (c >= '0' && c <= '9') return c - '0' + 52;
    if (c == '+' || c == '-') return 62;
    if (c == '/' || c == '_') return 63;
    return -1;
  };
  std::string out;
  out.reserve(in.size() / 4 * 3);
  unsigned bits = 0;
  int count = 0;
  ok = true;
  for (char c : in) {
    if (c == '=') break;
    const int v = value(c);
    if (v < 0) {
      if (c == '\n' || c == '\r' || c == ' ') continue;
      ok = false;
      return {};
    }
    bits = (bits << 6) | unsigned(v);
    count += 6;
    if (count >= 8) {
      count -= 8;
      out += char((bits >> count) & 0xFF);
    }
  }
  return out;
}

int ComponentBytes(int componentType) {
  switch (componentType) {
    case 5120: case 5121: return 1;
    case 5122: case 5123: return 2;
    case 5125: case 5126: return 4;
    default: return 0;
  }
}

int TypeComponents(const std::string& type) {
  if (type == "SCALAR") return 1;
  if (type == "VEC2") return 2;
  if (type == "VEC3") return 3;
  if (type == "VEC4") return 4;
  if (type == "MAT2") return 4;
  if (type == "MAT3") return 9;
  if (type == "MAT4") return 16;
  return 0;
}

class Expander {
 public:
  Expander(json& gltf, const std::vector<std::uint8_t>* glbBin, const std::string& file, const BufferFileReader& read)
      : _j(gltf), _glbBin(glbBin), _file(file), _read(read) {}

  Expected<ExpandedAsset> Run() {
    // The output BIN starts with the GLB's own BIN chunk when buffer 0 is that chunk.
    json& buffers = _j["buffers"];
    if (!buffers.is_array()) buffers = json::array();
    const bool binIsBuffer0 = _glbBin && !buffers.empty() && buffers[0].is_object() && !buffers[0].contains("uri");
    if (binIsBuffer0) _bin = *_glbBin;
    if (auto e = ExpandMeshopt()) return *e;
    if (auto e = ExpandDraco()) return *e;
    Compact(binIsBuffer0);
    for (const char* key : {"extensionsUsed", "extensionsRequired"}) {
      auto it = _j.find(key);
      if (it == _j.end() || !it->is_array()) continue;
      json kept = json::array();
      for (const json& e : *it) {
        if (!e.is_string() || (e != kDraco && e != kMeshoptExt && e != kMeshoptKhr)) kept.push_back(e);
      }
      *it = kept;
    }
    return ExpandedAsset{std::move(_j), std::move(_bin)};
  }

 private:
  Error Fail(const std::string& message, const std::string& pointer) const {
    return MakeError(ErrorCode::InvalidGltf, message, _file, pointer);
  }

  // Bytes of buffer `index`, loaded once (GLB chunk, data: URI or external file).
  Expected<const std::vector<std::uint8_t>*> Buffer(std::int64_t index, const std::string& pointer) {
    const json& buffers = _j["buffers"];
    if (index < 0 || std::size_t(index) >= buffers.size() || !buffers[index].is_object()) {
      return Fail("buffer " + std::to_string(index) + " does not exist", pointer);
    }
    if (auto it = _loaded.find(index); it != _loaded.end()) return &it->second;
    const json& b = buffers[index];
    const std::string bptr = "/buffers/" + std::to_string(index);
    std::vector<std::uint8_t> data;
    if (!b.contains("uri")) {
      if (index != 0 || !_glbBin) return Fail("buffer has no uri and no GLB BIN chunk", bptr);
      data = *_glbBin;
    } else if (!b["uri"].is_string()) {
      return Fail("uri must be a string", bptr + "/uri");
    } else {
      const std::string uri = b["uri"].get<std::string>();
      if (uri.rfind("data:", 0) == 0) {
        const auto comma = uri.find(',');
        if (comma == std::string::npos || uri.compare(comma - 7, 7, ";base64") != 0) {
          return Fail("data URI must be base64", bptr + "/uri");
        }
        bool ok = false;
        const std::string raw = Base64Decode(uri.substr(comma + 1), ok);
        if (!ok) return Fail("data URI is not valid base64", bptr + "/uri");
        data.assign(raw.begin(), raw.end());
      } else {
        auto r = _read(uri, bptr + "/uri");
        if (!r) return r.error();
        data = std::move(*r);
      }
    }
    const std::int64_t declared = IntAt(b, "byteLength", -1);
    if (declared < 0 || std::uint64_t(declared) > data.size()) {
      return Fail("byteLength " + std::to_string(declared) + " exceeds the buffer's " + std::to_string(data.size()) + " bytes",
                  bptr + "/byteLength");
    }
    return &(_loaded[index] = std::move(data));
  }

  std::size_t Append(const std::uint8_t* data, std::size_t size) {
    while (_bin.size() % 4) _bin.push_back(0);
    const std::size_t at = _bin.size();
    _bin.insert(_bin.end(), data, data + size);
    return at;
  }

  std::optional<Error> Reserve(std::uint64_t bytes, std::uint64_t compressed, const std::string& pointer) {
    if (bytes > MaxDecodedBytes(compressed)) {
      return Fail("declares " + std::to_string(bytes) + " decoded bytes from " + std::to_string(compressed) +
                  " compressed bytes, more than the codec can produce", pointer);
    }
    _total += bytes;
    if (_total > kMaxTotalDecoded) return Fail("decoded geometry exceeds 2 GiB", pointer);
    return std::nullopt;
  }

  // EXT_meshopt_compression: each compressed bufferView decodes to count * byteStride bytes.
  std::optional<Error> ExpandMeshopt() {
    json& views = _j["bufferViews"];
    if (!views.is_array()) return std::nullopt;
    for (std::size_t v = 0; v < views.size(); ++v) {
      json& view = views[v];
      if (!view.is_object() || !view.contains("extensions")) continue;
      json& exts = view["extensions"];
      const char* name = exts.contains(kMeshoptExt) ? kMeshoptExt : exts.contains(kMeshoptKhr) ? kMeshoptKhr : nullptr;
      if (!name) continue;
      const json& m = exts[name];
      const std::string ptr = "/bufferViews/" + std::to_string(v) + "/extensions/" + name;
      const std::int64_t count = IntAt(m, "count", -1), stride = IntAt(m, "byteStride", -1);
      const std::int64_t offset = IntAt(m, "byteOffset", 0), length = IntAt(m, "byteLength", -1);
      const std::string mode = m.value("mode", std::string());
      const std::string filter = m.value("filter", std::string("NONE"));
      if (count < 0) return Fail("count must be a non-negative integer", ptr + "/count");
      if (stride <= 0 || stride > 256) return Fail("invalid byteStride", ptr + "/byteStride");
      if (mode == "ATTRIBUTES" && stride % 4 != 0) return Fail("ATTRIBUTES byteStride must be a multiple of 4", ptr + "/byteStride");
      if ((mode == "TRIANGLES" || mode == "INDICES") && stride != 2 && stride != 4) return Fail("index byteStride must be 2 or 4", ptr + "/byteStride");
      if (mode == "TRIANGLES" && count % 3 != 0) return Fail("TRIANGLES count must be a multiple of 3", ptr + "/count");
      if (offset < 0 || length < 0) return Fail("invalid byteOffset/byteLength", ptr);
      auto src = Buffer(IntAt(m, "buffer", -1), ptr + "/buffer");
      if (!src) return src.error();
      if (std::uint64_t(offset) + std::uint64_t(length) > (*src)->size()) return Fail("compressed range exceeds its buffer", ptr + "/byteLength");
      const std::uint64_t bytes = std::uint64_t(count) * std::uint64_t(stride);
      if (auto e = Reserve(bytes, std::uint64_t(length), ptr + "/count")) return e;
      std::vector<std::uint8_t> out(bytes);
      const std::uint8_t* in = (*src)->data() + offset;
      int rc = -1;
      if (mode == "ATTRIBUTES") rc = meshopt_decodeVertexBuffer(out.data(), std::size_t(count), std::size_t(stride), in, std::size_t(length));
      else if (mode == "TRIANGLES") rc = meshopt_decodeIndexBuffer(out.data(), std::size_t(count), std::size_t(stride), in, std::size_t(length));
      else if (mode == "INDICES") rc = meshopt_decodeIndexSequence(out.data(), std::size_t(count), std::size_t(stride), in, std::size_t(length));
      else return Fail("unknown mode '" + mode + "'", ptr + "/mode");
      if (rc != 0) return Fail("meshopt data does not decode (error " + std::to_string(rc) + ")", ptr);
      if (filter == "OCTAHEDRAL") {
        if (stride != 4 && stride != 8) return Fail("OCTAHEDRAL filter needs byteStride 4 or 8", ptr + "/filter");
        meshopt_decodeFilterOct(out.data(), std::size_t(count), std::size_t(stride));
      } else if (filter == "QUATERNION") {
        if (stride != 8) return Fail("QUATERNION filter needs byteStride 8", ptr + "/filter");
        meshopt_decodeFilterQuat(out.data(), std::size_t(count), std::size_t(stride));
      } else if (filter == "EXPONENTIAL") {
        meshopt_decodeFilterExp(out.data(), std::size_t(count), std::size_t(stride));
      } else if (filter != "NONE") {
        return Fail("unknown filter '" + filter + "'", ptr + "/filter");
      }
      const std::size_t at = Append(out.data(), out.size());
      exts.erase(name);
      if (exts.empty()) view.erase("extensions");
      view["buffer"] = kBinPlaceholder;
      view["byteOffset"] = at;
      view["byteLength"] = bytes;
    }
    return std::nullopt;
  }

  template <class T>
  void WriteAttribute(const draco::PointAttribute& a, const draco::Mesh& mesh, int components, std::vector<std::uint8_t>& out) {
    std::vector<T> values(std::size_t(mesh.num_points()) * std::size_t(components));
    for (draco::PointIndex p(0); p < mesh.num_points(); ++p) {
      a.ConvertValue<T>(a.mapped_index(p), std::int8_t(components), values.data() + std::size_t(p.value()) * std::size_t(components));
    }
    out.resize(values.size() * sizeof(T));
    std::memcpy(out.data(), values.data(), out.size());
  }

  // KHR_draco_mesh_compression: the primitive's indices and listed attributes are decoded.
  std::optional<Error> ExpandDraco() {
    json& meshes = _j["meshes"];
    json& accessors = _j["accessors"];
    json& views = _j["bufferViews"];
    if (!meshes.is_array()) return std::nullopt;
    for (std::size_t mi = 0; mi < meshes.size(); ++mi) {
      if (!meshes[mi].is_object() || !meshes[mi].contains("primitives") || !meshes[mi]["primitives"].is_array()) continue;
      json& prims = meshes[mi]["primitives"];
      for (std::size_t pi = 0; pi < prims.size(); ++pi) {
        json& prim = prims[pi];
        if (!prim.is_object() || !prim.contains("extensions") || !prim["extensions"].contains(kDraco)) continue;
        const std::string ptr = "/meshes/" + std::to_string(mi) + "/primitives/" + std::to_string(pi) + "/extensions/" + kDraco;
        const json& d = prim["extensions"][kDraco];
        const std::int64_t vi = IntAt(d, "bufferView", -1);
        if (!views.is_array() || vi < 0 || std::size_t(vi) >= views.size()) return Fail("bufferView does not exist", ptr + "/bufferView");
        const json& view = views[vi];
        const std::int64_t off = IntAt(view, "byteOffset", 0), len = IntAt(view, "byteLength", -1);
        auto src = Buffer(IntAt(view, "buffer", -1), "/bufferViews/" + std::to_string(vi) + "/buffer");
        if (!src) return src.error();
        if (off < 0 || len < 0 || std::uint64_t(off) + std::uint64_t(len) > (*src)->size()) {
          return Fail("bufferView exceeds its buffer", "/bufferViews/" + std::to_string(vi) + "/byteLength");
        }
        // Bound the declared output before decoding: accessors say how much comes out.
        std::uint64_t declared = 0;
        auto accessorAt = [&](std::int64_t a) -> json* {
          return accessors.is_array() && a >= 0 && std::size_t(a) < accessors.size() && accessors[a].is_object() ? &accessors[a] : nullptr;
        };
        std::vector<std::pair<std::string, json*>> targets;  // (attribute name or "", accessor)
        if (prim.contains("indices")) {
          json* acc = accessorAt(IntAt(prim, "indices", -1));
          if (!acc) return Fail("indices accessor does not exist", ptr);
          targets.push_back({"", acc});
        }
        if (!d.contains("attributes") || !d["attributes"].is_object()) return Fail("attributes missing", ptr + "/attributes");
        for (auto it = d["attributes"].begin(); it != d["attributes"].end(); ++it) {
          if (!prim.contains("attributes") || !prim["attributes"].contains(it.key())) {
            return Fail("attribute " + it.key() + " is not in the primitive's attributes", ptr + "/attributes/" + it.key());
          }
          json* acc = accessorAt(IntAt(prim["attributes"], it.key().c_str(), -1));
          if (!acc) return Fail("accessor of " + it.key() + " does not exist", "/meshes/" + std::to_string(mi) + "/primitives/" + std::to_string(pi) + "/attributes/" + it.key());
          targets.push_back({it.key(), acc});
        }
        for (auto& [name, acc] : targets) {
          declared += std::uint64_t(std::max<std::int64_t>(IntAt(*acc, "count", 0), 0)) *
                      std::uint64_t(ComponentBytes(int(IntAt(*acc, "componentType", 0))) * TypeComponents(acc->value("type", std::string())));
        }
        if (auto e = Reserve(declared, std::uint64_t(len), ptr)) return e;

        draco::DecoderBuffer buffer;
        buffer.Init(reinterpret_cast<const char*>((*src)->data() + off), std::size_t(len));
        draco::Decoder decoder;
        auto decoded = decoder.DecodeMeshFromBuffer(&buffer);
        if (!decoded.ok()) return Fail(std::string("Draco data does not decode: ") + decoded.status().error_msg(), ptr);
        std::unique_ptr<draco::Mesh> mesh = std::move(decoded).value();
        for (auto& [name, acc] : targets) {
          const int ct = int(IntAt(*acc, "componentType", 0));
          const int comps = TypeComponents(acc->value("type", std::string()));
          std::vector<std::uint8_t> out;
          std::string aptr = name.empty() ? ptr : ptr + "/attributes/" + name;
          if (name.empty()) {
            const std::size_t n = std::size_t(mesh->num_faces()) * 3;
            if (IntAt(*acc, "count", -1) != std::int64_t(n)) return Fail("indices count differs from the Draco face count", aptr);
            const int size = ComponentBytes(ct);
            if (ct != 5121 && ct != 5123 && ct != 5125) return Fail("indices componentType must be unsigned", aptr);
            out.resize(n * std::size_t(size));
            for (draco::FaceIndex f(0); f < mesh->num_faces(); ++f) {
              for (int k = 0; k < 3; ++k) {
                const std::uint32_t v = mesh->face(f)[k].value();
                if (size < 4 && v >= (1u << (8 * size))) return Fail("index exceeds the accessor's componentType", aptr);
                std::memcpy(out.data() + (std::size_t(f.value()) * 3 + std::size_t(k)) * std::size_t(size), &v, std::size_t(size));
              }
            }
          } else {
            const draco::PointAttribute* a = mesh->GetAttributeByUniqueId(std::uint32_t(IntAt(d["attributes"], name.c_str(), -1)));
            if (!a) return Fail("Draco stream has no attribute with this id", aptr);
            if (IntAt(*acc, "count", -1) != std::int64_t(mesh->num_points())) return Fail("accessor count differs from the Draco point count", aptr);
            if (comps <= 0 || comps > 16) return Fail("accessor type is invalid", aptr);
            switch (ct) {
              case 5126: WriteAttribute<float>(*a, *mesh, comps, out); break;
              case 5120: WriteAttribute<std::int8_t>(*a, *mesh, comps, out); break;
              case 5121: WriteAttribute<std::uint8_t>(*a, *mesh, comps, out); break;
              case 5122: WriteAttribute<std::int16_t>(*a, *mesh, comps, out); break;
              case 5123: WriteAttribute<std::uint16_t>(*a, *mesh, comps, out); break;
              case 5125: WriteAttribute<std::uint32_t>(*a, *mesh, comps, out); break;
              default: return Fail("accessor componentType is invalid", aptr);
            }
          }
          const std::size_t at = Append(out.data(), out.size());
          json nv = {{"buffer", kBinPlaceholder}, {"byteOffset", at}, {"byteLength", out.size()}};
          views.push_back(nv);
          (*acc)["bufferView"] = views.size() - 1;
          (*acc)["byteOffset"] = 0;
          acc->erase("sparse");  // Draco output is the whole attribute
        }
        prim["extensions"].erase(kDraco);
        if (prim["extensions"].empty()) prim.erase("extensions");
      }
    }
    return std::nullopt;
  }

  // Output buffer 0 is the new BIN; buffers no bufferView uses any more are dropped.
  void Compact(bool binIsBuffer0) {
    json& buffers = _j["buffers"];
    json& views = _j["bufferViews"];
    if (!views.is_array()) views = json::array();
    std::vector<bool> used(buffers.size(), false);
    for (json& v : views) {
      const std::int64_t b = IntAt(v, "buffer", -1);
      if (b >= 0 && std::size_t(b) < used.size()) used[b] = true;
    }
    std::vector<std::int64_t> remap(buffers.size(), -1);
    json out = json::array();
    out.push_back(json{{"byteLength", 0}});
    if (binIsBuffer0) remap[0] = 0;
    for (std::size_t b = binIsBuffer0 ? 1 : 0; b < buffers.size(); ++b) {
      if (!used[b]) continue;
      remap[b] = std::int64_t(out.size());
      out.push_back(buffers[b]);
    }
    for (json& v : views) {
      const std::int64_t b = IntAt(v, "buffer", -1);
      if (b == kBinPlaceholder) v["buffer"] = 0;
      else if (b >= 0 && std::size_t(b) < remap.size() && remap[b] >= 0) v["buffer"] = remap[b];
    }
    while (_bin.size() % 4) _bin.push_back(0);
    out[0]["byteLength"] = _bin.size();
    buffers = out;
  }

  static constexpr std::int64_t kBinPlaceholder = -1000;
  json& _j;
  const std::vector<std::uint8_t>* _glbBin;
  const std::string& _file;
  const BufferFileReader& _read;
  std::vector<std::uint8_t> _bin;
  std::map<std::int64_t, std::vector<std::uint8_t>> _loaded;
  std::uint64_t _total = 0;
};

}  // namespace

// meshopt's codecs spend at least 2 bits per 16 vertex bytes (vertex codec) and about a byte
// per index (index codecs); Draco streams are bounded the same generous way. A view that
// claims more than 128 decoded bytes per compressed byte (+1 MiB) cannot be genuine.
std::uint64_t MaxDecodedBytes(std::uint64_t compressedBytes) { return compressedBytes * 128 + (std::uint64_t(1) << 20); }

bool UsesGeometryCompression(const json& gltf) {
  return ListContains(gltf, "extensionsUsed", kDraco) || ListContains(gltf, "extensionsUsed", kMeshoptExt) ||
         ListContains(gltf, "extensionsUsed", kMeshoptKhr) || ListContains(gltf, "extensionsRequired", kDraco) ||
         ListContains(gltf, "extensionsRequired", kMeshoptExt) || ListContains(gltf, "extensionsRequired", kMeshoptKhr);
}

Expected<ExpandedAsset> ExpandGeometryCompression(json gltf, const std::vector<std::uint8_t>* glbBin,
                                                  const std::string& file, const BufferFileReader& readFile) {
  Expander e(gltf, glbBin, file, readFile);
  return e.Run();
}

}  // namespace hdgltf::gltf
