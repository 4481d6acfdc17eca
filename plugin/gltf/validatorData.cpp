// Data rules of the validation pass (validator.h), over the buffers' bytes: accessor min/max
// against the values, finite floats, sparse indices, skinning weights and joints, indices,
// normals, tangents and colors, animation inputs and rotation outputs.
#include "validator.h"

#include <functional>
#include <optional>

#include "validatorChecker.h"

namespace hdgltf::gltf {

namespace {

// Skinning data per primitive: weights non-negative and summing to 1 per vertex over every
// WEIGHTS set, joint indices inside the skin of every node that draws the mesh.
template <class Read, class Span>
void Weights(validation::Checker& c, Read& read, Span& span) {
  using nlohmann::json;
  const json* meshes = c.Array("meshes");
  if (!meshes) return;
  // The fewest joints among the skins of the nodes drawing each mesh.
  std::vector<std::size_t> joints(meshes->size(), std::size_t(-1));
  if (const json* nodes = c.Array("nodes")) {
    for (const json& n : *nodes) {
      if (!n.is_object() || !n.contains("mesh") || !n["mesh"].is_number_integer() || n["mesh"].get<std::int64_t>() < 0 ||
          n["mesh"].get<std::size_t>() >= meshes->size()) {
        continue;
      }
      const json* skin = n.contains("skin") ? c.Element("skins", n["skin"]) : nullptr;
      if (skin && skin->contains("joints") && (*skin)["joints"].is_array()) {
        std::size_t& m = joints[n["mesh"].get<std::size_t>()];
        m = std::min(m, (*skin)["joints"].size());
      }
    }
  }
  for (std::size_t mi = 0; mi < meshes->size(); ++mi) {
    const json& mesh = (*meshes)[mi];
    if (!mesh.is_object() || !mesh.contains("primitives") || !mesh["primitives"].is_array()) continue;
    for (std::size_t pi = 0; pi < mesh["primitives"].size(); ++pi) {
      const json& p = mesh["primitives"][pi];
      if (!p.is_object() || !p.contains("attributes") || !p["attributes"].is_object()) continue;
      const json& attrs = p["attributes"];
      std::vector<double> sum;
      bool readAll = true, quantized = false;
      for (int set = 0; attrs.contains("WEIGHTS_" + std::to_string(set)); ++set) {
        const json& index = attrs["WEIGHTS_" + std::to_string(set)];
        if (!index.is_number_integer() || index.get<std::int64_t>() < 0 || index.get<std::size_t>() >= c.Count("accessors")) {
          readAll = false;
          break;
        }
        std::vector<double> w;
        int n = 0;
        if (!read(index.get<std::size_t>(), w, n) || n != 4) {
          readAll = false;
          break;
        }
        const json& acc = (*c.Array("accessors"))[index.get<std::size_t>()];
        quantized = quantized || acc.value("componentType", 5126) != 5126;
        const std::string ptr = "/accessors/" + std::to_string(index.get<std::size_t>());
        if (sum.empty()) sum.assign(w.size() / 4, 0.0);
        if (sum.size() * 4 != w.size()) {
          readAll = false;
          break;
        }
        for (std::size_t k = 0; k < w.size(); ++k) {
          if (w[k] < 0) {
            c.Error("ACCESSOR_WEIGHTS_NEGATIVE", ptr, "weights element " + std::to_string(k / 4) + " (component " + std::to_string(k % 4) +
                                                          ") is negative");
            readAll = false;
            break;
          }
          sum[k / 4] += w[k];
        }
        if (!readAll) break;
      }
      // Float weights within 2e-3 of 1; quantized ones within their steps.
      const double tolerance = quantized ? 4.0 * 4.0 / 255.0 : 2e-3;
      for (std::size_t v = 0; readAll && v < sum.size(); ++v) {
        if (std::abs(sum[v] - 1.0) > tolerance) {
          c.Error("ACCESSOR_WEIGHTS_NON_NORMALIZED", "/accessors/" + std::to_string(attrs["WEIGHTS_0"].get<std::size_t>()),
                  "weights of vertex " + std::to_string(v) + " sum to " + validation::Checker::FormatNumber(sum[v]) + ", not 1");
          break;
        }
      }
      // Joint indices (unsigned byte or short) inside the skin.
      if (joints[mi] == std::size_t(-1)) continue;
      for (int set = 0; attrs.contains("JOINTS_" + std::to_string(set)); ++set) {
        const json& index = attrs["JOINTS_" + std::to_string(set)];
        const json* acc = c.Element("accessors", index);
        if (!acc || !acc->contains("bufferView") || acc->contains("sparse") || acc->value("type", std::string()) != "VEC4") continue;
        const int ct = acc->value("componentType", 0), size = ct == 5121 ? 1 : ct == 5123 ? 2 : 0;
        const std::uint64_t count = acc->value("count", std::uint64_t(0));
        std::uint64_t stride = 0;
        const unsigned char* d = size ? span((*acc)["bufferView"], acc->value("byteOffset", std::uint64_t(0)), count, std::uint64_t(4 * size), stride) : nullptr;
        for (std::uint64_t e = 0; d && e < count; ++e) {
          for (int k = 0; k < 4; ++k) {
            std::uint16_t j = 0;
            std::memcpy(&j, d + e * stride + std::uint64_t(k * size), std::size_t(size));
            if (j >= joints[mi]) {
              c.Error("ACCESSOR_JOINTS_INDEX_OOB", "/accessors/" + std::to_string(index.get<std::size_t>()),
                      "joints element " + std::to_string(e) + " (component " + std::to_string(k) + ") is " + std::to_string(j) +
                          ", past the skin's " + std::to_string(joints[mi]) + " joints");
              d = nullptr;
              break;
            }
          }
        }
      }
    }
  }
}

// Vertex and index data per primitive: indices inside the vertices and never the restart
// value, unit normals, tangents of unit xyz with w = ±1, float colors inside 0..1.
template <class Read, class Span>
void PrimitiveData(validation::Checker& c, Read& read, Span& span) {
  using nlohmann::json;
  const json* meshes = c.Array("meshes");
  std::set<std::size_t> normals, tangents, colors;
  for (std::size_t mi = 0; meshes && mi < meshes->size(); ++mi) {
    const json& mesh = (*meshes)[mi];
    if (!mesh.is_object() || !mesh.contains("primitives") || !mesh["primitives"].is_array()) continue;
    for (const json& p : mesh["primitives"]) {
      if (!p.is_object() || !p.contains("attributes") || !p["attributes"].is_object()) continue;
      const json& attrs = p["attributes"];
      auto index = [&](const char* key) -> std::optional<std::size_t> {
        if (!attrs.contains(key) || !c.Element("accessors", attrs[key])) return std::nullopt;
        return attrs[key].get<std::size_t>();
      };
      if (auto n = index("NORMAL")) normals.insert(*n);
      if (auto t = index("TANGENT")) tangents.insert(*t);
      for (auto it = attrs.begin(); it != attrs.end(); ++it) {
        if (it.key().rfind("COLOR_", 0) == 0 && c.Element("accessors", *it)) colors.insert(it->get<std::size_t>());
      }
      // Indices against the vertex count (POSITION's).
      const json* pos = attrs.contains("POSITION") ? c.Element("accessors", attrs["POSITION"]) : nullptr;
      const json* ix = p.contains("indices") ? c.Element("accessors", p["indices"]) : nullptr;
      if (!pos || !ix || !ix->contains("bufferView") || ix->contains("sparse") || ix->value("type", std::string()) != "SCALAR") continue;
      const int ct = ix->value("componentType", 0), size = ct == 5121 ? 1 : ct == 5123 ? 2 : ct == 5125 ? 4 : 0;
      const std::uint64_t count = ix->value("count", std::uint64_t(0)), vertices = pos->value("count", std::uint64_t(0));
      std::uint64_t stride = 0;
      const unsigned char* d = size ? span((*ix)["bufferView"], ix->value("byteOffset", std::uint64_t(0)), count, std::uint64_t(size), stride) : nullptr;
      const std::uint64_t restart = size == 1 ? 0xFFu : size == 2 ? 0xFFFFu : 0xFFFFFFFFu;
      const std::string ptr = "/accessors/" + std::to_string(p["indices"].get<std::size_t>());
      const bool triangles = !p.contains("mode") || p["mode"] == 4;
      std::uint64_t degenerate = 0;
      std::uint32_t tri[3] = {0, 0, 0};
      for (std::uint64_t e = 0; d && e < count; ++e) {
        std::uint32_t v = 0;
        std::memcpy(&v, d + e * stride, std::size_t(size));
        tri[e % 3] = v;
        if (triangles && e % 3 == 2) degenerate += tri[0] == tri[1] || tri[1] == tri[2] || tri[0] == tri[2];
        if (triangles && d && e + 1 == count && degenerate) {
          c.Add("ACCESSOR_INDEX_TRIANGLE_DEGENERATE", Severity::Info, ptr,
                "the indices hold " + std::to_string(degenerate) + " degenerate triangles (of " + std::to_string(count / 3) + ")");
        }
        if (v == restart) {
          c.Error("ACCESSOR_INDEX_PRIMITIVE_RESTART", ptr, "index " + std::to_string(e) + " is the primitive restart value " + std::to_string(v));
          break;
        }
        if (v >= vertices) {
          c.Error("ACCESSOR_INDEX_OOB", ptr, "index " + std::to_string(e) + " (" + std::to_string(v) + ") is past the " + std::to_string(vertices) + " vertices");
          break;
        }
      }
    }
  }
  auto each = [&](const std::set<std::size_t>& set, int components, const std::function<bool(const double*)>& ok, const char* code, const char* what) {
    for (std::size_t i : set) {
      const json& a = (*c.Array("accessors"))[i];
      if (a.value("componentType", 0) != 5126 && code != std::string("ACCESSOR_NON_CLAMPED")) continue;
      std::vector<double> v;
      int n = 0;
      if (!read(i, v, n) || n != components) continue;
      for (std::size_t e = 0; e + std::size_t(components) <= v.size(); e += std::size_t(components)) {
        if (!ok(&v[e])) {
          c.Error(code, "/accessors/" + std::to_string(i), std::string(what) + " " + std::to_string(e / std::size_t(components)));
          break;
        }
      }
    }
  };
  auto unit = [](const double* x) { return std::abs(std::sqrt(x[0] * x[0] + x[1] * x[1] + x[2] * x[2]) - 1.0) <= 6e-4; };
  each(normals, 3, unit, "ACCESSOR_VECTOR3_NON_UNIT", "the normal is not of unit length at vertex");
  each(tangents, 4, unit, "ACCESSOR_VECTOR3_NON_UNIT", "the tangent's xyz is not of unit length at vertex");
  each(tangents, 4, [](const double* x) { return x[3] == 1.0 || x[3] == -1.0; }, "ACCESSOR_INVALID_SIGN", "the tangent's w is not 1 or -1 at vertex");
  for (int components : {3, 4}) {
    each(colors, components, [components](const double* x) {
      for (int k = 0; k < components; ++k) {
        if (x[k] < 0.0 || x[k] > 1.0) return false;
      }
      return true;
    }, "ACCESSOR_NON_CLAMPED", "the color is not inside 0..1 at vertex");
  }
}

}  // namespace

void ValidateData(const nlohmann::json& gltf, const std::vector<const std::vector<unsigned char>*>& buffers, const std::string& file,
                  std::vector<Diagnostic>& out) {
  using namespace validation;
  Checker c(gltf, file, out);
  const json* accessors = c.Array("accessors");
  if (!accessors) return;
  // The bytes `count` elements of `element` bytes span in buffer view `viewIndex` from
  // `offset` (its byteStride, else tight); null when they are not all at hand.
  auto span = [&](const json& viewIndex, std::uint64_t offset, std::uint64_t count, std::uint64_t element, std::uint64_t& stride) -> const unsigned char* {
    const json* view = c.Element("bufferViews", viewIndex);
    if (!view || !view->contains("buffer") || !(*view)["buffer"].is_number_integer() || count == 0) return nullptr;
    const auto b = (*view)["buffer"].get<std::int64_t>();
    if (b < 0 || std::size_t(b) >= buffers.size() || !buffers[std::size_t(b)]) return nullptr;
    const auto& bytes = *buffers[std::size_t(b)];
    stride = view->value("byteStride", element);
    const std::uint64_t start = view->value("byteOffset", std::uint64_t(0)) + offset;
    if (stride < element || count > (std::uint64_t(1) << 26)) return nullptr;
    if (start + stride * (count - 1) + element > bytes.size() || offset + stride * (count - 1) + element > view->value("byteLength", std::uint64_t(0))) {
      return nullptr;
    }
    return bytes.data() + start;
  };
  auto component = [](const unsigned char* p, int ct) {
    switch (ct) {
      case 5126: { float f; std::memcpy(&f, p, 4); return double(f); }
      case 5120: { std::int8_t x; std::memcpy(&x, p, 1); return std::max(double(x) / 127.0, -1.0); }
      case 5121: return double(*p) / 255.0;
      case 5122: { std::int16_t x; std::memcpy(&x, p, 2); return std::max(double(x) / 32767.0, -1.0); }
      case 5123: { std::uint16_t x; std::memcpy(&x, p, 2); return double(x) / 65535.0; }
      default: return 0.0;
    }
  };
  // Sparse indices (strictly increasing, inside the accessor); read into `indices`. False
  // when they break a rule (reported) or are not at hand.
  auto sparseIndices = [&](const json& a, const std::string& ptr, std::vector<std::uint64_t>& indices) {
    const json& sp = a["sparse"];
    if (!sp.is_object() || !sp.contains("indices") || !sp["indices"].is_object() || !sp.value("count", json()).is_number_unsigned()) return false;
    const json& ix = sp["indices"];
    const int ct = ix.value("componentType", 0), size = ComponentSize(ct);
    std::uint64_t stride = 0;
    const std::uint64_t n = sp["count"].get<std::uint64_t>();
    const unsigned char* p = size && (ct == 5121 || ct == 5123 || ct == 5125) && ix.contains("bufferView")
                                 ? span(ix["bufferView"], ix.value("byteOffset", std::uint64_t(0)), n, std::uint64_t(size), stride)
                                 : nullptr;
    if (!p) return false;
    const std::uint64_t count = a.value("count", std::uint64_t(0));
    indices.resize(std::size_t(n));
    for (std::uint64_t e = 0; e < n; ++e) {
      std::uint32_t v = 0;
      std::memcpy(&v, p + e * stride, std::size_t(size));  // little-endian: the low bytes
      indices[std::size_t(e)] = v;
      if (v >= count) {
        c.Error("ACCESSOR_SPARSE_INDEX_OOB", ptr + "/sparse", "sparse index " + std::to_string(e) + " (" + std::to_string(v) +
                                                                  ") is not less than the accessor's count " + std::to_string(count));
        return false;
      }
      if (e > 0 && v <= indices[std::size_t(e) - 1]) {
        c.Error("ACCESSOR_SPARSE_INDICES_NON_INCREASING", ptr + "/sparse",
                "sparse index " + std::to_string(e) + " (" + std::to_string(v) + ") is not greater than the previous");
        return false;
      }
    }
    return true;
  };
  // Reads accessor `i`'s float components (FLOAT, or normalized integers), zeros without a
  // buffer view, with its sparse values applied; false when its data is not at hand.
  auto read = [&](std::size_t i, std::vector<double>& values, int& components) {
    const json& a = (*accessors)[i];
    if (!a.is_object()) return false;
    const std::string ptr = "/accessors/" + std::to_string(i);
    std::vector<std::uint64_t> indices;
    const bool sparse = a.contains("sparse");
    if (sparse && !sparseIndices(a, ptr, indices)) return false;
    components = ComponentCount(a.value("type", std::string()));
    const int ct = a.value("componentType", 0), size = ComponentSize(ct);
    if (!components || !size || (ct != 5126 && !a.value("normalized", false))) return false;
    const std::uint64_t count = a.value("count", std::uint64_t(0)), element = std::uint64_t(components) * std::uint64_t(size);
    if (count == 0 || count > (std::uint64_t(1) << 26)) return false;
    values.assign(std::size_t(count * std::uint64_t(components)), 0.0);
    auto fill = [&](const unsigned char* p, std::uint64_t stride, std::uint64_t n, const std::uint64_t* at) {
      for (std::uint64_t e = 0; e < n; ++e) {
        const std::size_t to = std::size_t(at ? at[e] : e) * std::size_t(components);
        for (int k = 0; k < components; ++k) values[to + std::size_t(k)] = component(p + e * stride + std::uint64_t(k * size), ct);
      }
    };
    std::uint64_t stride = 0;
    if (a.contains("bufferView")) {
      const unsigned char* p = span(a["bufferView"], a.value("byteOffset", std::uint64_t(0)), count, element, stride);
      if (!p) return false;
      fill(p, stride, count, nullptr);
    }
    if (sparse) {
      const json& vals = a["sparse"].value("values", json());
      const unsigned char* p = vals.is_object() && vals.contains("bufferView")
                                   ? span(vals["bufferView"], vals.value("byteOffset", std::uint64_t(0)), indices.size(), element, stride)
                                   : nullptr;
      if (!p) return false;
      fill(p, element, indices.size(), indices.data());  // sparse values are tightly packed
    }
    return true;
  };
  // Sparse indices of accessors whose values are not read as floats are checked too.
  for (std::size_t i = 0; i < accessors->size(); ++i) {
    const json& a = (*accessors)[i];
    if (!a.is_object() || !a.contains("sparse")) continue;
    const int ct = a.value("componentType", 0);
    if (ct == 5126 || a.value("normalized", false)) continue;  // read() checks them
    std::vector<std::uint64_t> indices;
    sparseIndices(a, "/accessors/" + std::to_string(i), indices);
  }
  Weights(c, read, span);
  PrimitiveData(c, read, span);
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
