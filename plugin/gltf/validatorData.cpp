// Data rules of the validation pass (validator.h): accessor min/max against the values,
// finite floats, animation inputs and rotation outputs, over the buffers' bytes.
#include "validator.h"

#include "validatorChecker.h"

namespace hdgltf::gltf {

void ValidateData(const nlohmann::json& gltf, const std::vector<const std::vector<unsigned char>*>& buffers, const std::string& file,
                  std::vector<Diagnostic>& out) {
  using namespace validation;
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
