// The USD ASCII writer: UsdGeom prims for the render index's hierarchy, UsdShade
// UsdPreviewSurface networks for its materials, UsdLux lights. Walks are iterative: a
// hierarchy of any depth is written without recursion (nesting is indented to 8 levels).
#include "usdaWriter.h"

#include <algorithm>
#include <sstream>
#include <unordered_map>
#include <unordered_set>

#include <glm/gtc/matrix_inverse.hpp>
#include <glm/vector_relational.hpp>

#include "hdgltf/schema/nodeRegistry.h"
#include "hdgltf/schema/tokens.h"

namespace hdgltf::cli {
namespace {

// --- Material networks -> UsdPreviewSurface ----------------------------------------------

struct NetView {
  const MaterialNetwork& net;
  const MaterialNode* Node(const PrimPath& p) const {
    auto it = net.nodes.find(p);
    return it == net.nodes.end() ? nullptr : &it->second;
  }
  std::optional<MaterialConnection> Conn(const MaterialNode& n, const Token& input) const {
    auto it = n.inputConnections.find(input);
    if (it == n.inputConnections.end() || it->second.empty()) return std::nullopt;
    return it->second.front();
  }
  const Value* Param(const MaterialNode& n, const Token& input) const {
    auto it = n.parameters.find(input);
    return it == n.parameters.end() ? nullptr : &it->second;
  }
  template <class T>
  T Get(const MaterialNode& n, const Token& input, T fallback) const {
    const Value* v = Param(n, input);
    if (!v) return fallback;
    if constexpr (std::is_same_v<T, float>) return float(AsDouble(*v, fallback));
    else if constexpr (std::is_same_v<T, int>) return int(AsDouble(*v, fallback));
    else return ValueGetOr(*v, fallback);
  }
};

class UsdMaterialWriter {
 public:
  UsdMaterialWriter(const NetView& v, const std::string& usdPath, TextureFiles& files, std::vector<std::string>& warnings,
                    const std::string& materialId)
      : _v(v), _path(usdPath), _files(files), _warnings(warnings), _id(materialId) {}

  std::string Write(const MaterialNode& surface) {
    const auto& in = NodeInputTokens();
    const auto& types = NodeTypeTokens();
    std::ostringstream& s = _surface;
    // Base color and alpha.
    bool opacityConnected = false;
    const int alphaMode = _v.Get<int>(surface, in.alpha_mode, 0);
    const bool unlit = _v.Get<bool>(surface, in.unlit, false);
    const char* colorInput = unlit ? "emissiveColor" : "diffuseColor";
    // A dielectric whose F0 is a color at full specular weight (KHR_materials_specular,
    // KHR_materials_pbrSpecularGlossiness) is UsdPreviewSurface's specular workflow:
    // specularColor = F0 = min(((ior - 1) / (ior + 1))^2 specular_color, 1).
    _specularWorkflow = !unlit && !_v.Conn(surface, in.metallic) && _v.Get<float>(surface, in.metallic, 1.0f) == 0.0f &&
                        !_v.Conn(surface, in.specular) && _v.Get<float>(surface, in.specular, 1.0f) == 1.0f &&
                        (_v.Conn(surface, in.specular_color) || _v.Get<glm::vec3>(surface, in.specular_color, glm::vec3(1.0f)) != glm::vec3(1.0f));
    if (unlit) {
      s << "            color3f inputs:diffuseColor = (0, 0, 0)\n";
      _warnings.push_back(_id + ": KHR_materials_unlit written as emissiveColor = base color, diffuseColor = 0");
    }
    auto baseConn = _v.Conn(surface, in.base_color);
    if (const MaterialNode* mul = baseConn ? _v.Node(baseConn->upstreamNode) : nullptr; mul && mul->nodeTypeId == types.multiply_color3FA) {
      // KHR_materials_pbrSpecularGlossiness's c_diff = diffuse (1 - max(F0)) per texel:
      // UsdUVTexture has no such product, so the diffuse is written without it.
      _warnings.push_back(_id + ": input base_color is the diffuse times a per-texel 1 - max(F0) (KHR_materials_pbrSpecularGlossiness), "
                                "which UsdPreviewSurface cannot express; diffuseColor written without that factor");
      baseConn = _v.Conn(*mul, in.in1);
      if (!baseConn) {
        s << "            color3f inputs:" << colorInput << " = " << Tuple(_v.Get<glm::vec3>(*mul, in.in1, glm::vec3(0.0f)), 3) << "\n";
      }
    }
    if (auto c = baseConn; c && _v.Conn(surface, in.base_color)) {
      const MaterialNode* t = _v.Node(c->upstreamNode);
      if (t && t->nodeTypeId == types.gltf_colorimage) {
        const glm::vec4 f = _v.Get<glm::vec4>(*t, in.color, glm::vec4(1.0f));
        const std::string tex = Texture(c->upstreamNode, *t, f, glm::vec4(0.0f));
        if (!tex.empty()) {
          s << "            color3f inputs:" << colorInput << ".connect = <" << tex << ".outputs:rgb>\n";
          if (alphaMode != 0 && _v.Conn(surface, in.alpha)) {
            s << "            float inputs:opacity.connect = <" << tex << ".outputs:a>\n";
            opacityConnected = true;
          }
        }
      } else {
        Unsupported("base_color", c->upstreamNode);
      }
    } else if (!_v.Conn(surface, in.base_color)) {
      s << "            color3f inputs:" << colorInput << " = " << Tuple(_v.Get<glm::vec3>(surface, in.base_color, glm::vec3(1.0f)), 3) << "\n";
    }
    if (alphaMode != 0 && !opacityConnected) s << "            float inputs:opacity = " << Num(_v.Get<float>(surface, in.alpha, 1.0f)) << "\n";
    if (alphaMode == 1) s << "            float inputs:opacityThreshold = " << Num(_v.Get<float>(surface, in.alpha_cutoff, 0.5f)) << "\n";
    if (unlit) return Finish();

    // Metallic and roughness: constants, or image -> extract(index) -> multiply(factor).
    for (const auto& [input, name] : {std::pair{in.metallic, "metallic"}, std::pair{in.roughness, "roughness"}}) {
      if (_specularWorkflow && input == in.metallic) continue;
      if (auto c = _v.Conn(surface, input)) {
        std::string out = ChannelChain(c->upstreamNode);
        if (out.empty() && input == in.roughness) out = GlossinessChain(c->upstreamNode);
        if (!out.empty()) s << "            float inputs:" << name << ".connect = <" << out << ">\n";
        else Unsupported(name, c->upstreamNode);
      } else {
        s << "            float inputs:" << name << " = " << Num(_v.Get<float>(surface, input, 1.0f)) << "\n";
      }
    }
    // Normal map: 8-bit tangent-space normal, scale (2s, 2s, 2, 1), bias (-s, -s, -1, 0), raw.
    if (auto c = _v.Conn(surface, in.normal)) {
      const MaterialNode* t = _v.Node(c->upstreamNode);
      if (t && t->nodeTypeId == types.gltf_normalmap) {
        const float k = _v.Get<float>(*t, in.normal_scale, 1.0f);
        const std::string tex = Texture(c->upstreamNode, *t, {2 * k, 2 * k, 2, 1}, {-k, -k, -1, 0});
        if (!tex.empty()) s << "            normal3f inputs:normal.connect = <" << tex << ".outputs:rgb>\n";
      } else {
        Unsupported("normal", c->upstreamNode);
      }
    }
    // Occlusion: mix(1, R, strength) = R * strength + (1 - strength).
    if (auto c = _v.Conn(surface, in.occlusion)) {
      const MaterialNode* mix = _v.Node(c->upstreamNode);
      std::optional<MaterialConnection> fg = mix && mix->nodeTypeId == types.mix_float ? _v.Conn(*mix, in.fg) : std::nullopt;
      const MaterialNode* t = fg ? _v.Node(fg->upstreamNode) : nullptr;
      if (t && t->nodeTypeId == types.gltf_image_float && _v.Get<float>(*mix, in.bg, 1.0f) == 1.0f) {
        const float k = _v.Get<float>(*mix, in.mix, 1.0f);
        const std::string tex = Texture(fg->upstreamNode, *t, {k, k, k, 1}, {1 - k, 1 - k, 1 - k, 0});
        if (!tex.empty()) s << "            float inputs:occlusion.connect = <" << tex << ".outputs:r>\n";
      } else {
        Unsupported("occlusion", c->upstreamNode);
      }
    }
    // Emission: factor (x texture) x emissive_strength.
    const float strength = _v.Get<float>(surface, in.emissive_strength, 1.0f);
    if (auto c = _v.Conn(surface, in.emissive)) {
      const MaterialNode* t = _v.Node(c->upstreamNode);
      if (t && t->nodeTypeId == types.gltf_image_color3) {
        const glm::vec3 f = _v.Get<glm::vec3>(*t, in.factor, glm::vec3(1.0f)) * strength;
        const std::string tex = Texture(c->upstreamNode, *t, glm::vec4(f, 1.0f), glm::vec4(0.0f));
        if (!tex.empty()) s << "            color3f inputs:emissiveColor.connect = <" << tex << ".outputs:rgb>\n";
      } else {
        Unsupported("emissive", c->upstreamNode);
      }
    } else {
      const glm::vec3 e = _v.Get<glm::vec3>(surface, in.emissive, glm::vec3(0.0f)) * strength;
      if (e != glm::vec3(0.0f)) s << "            color3f inputs:emissiveColor = " << Tuple(e, 3) << "\n";
    }
    const float ior = _v.Get<float>(surface, in.ior, 1.5f);
    if (ior != 1.5f) s << "            float inputs:ior = " << Num(ior) << "\n";
    // Clearcoat: constants only (UsdPreviewSurface has no coat normal).
    if (_v.Conn(surface, in.clearcoat) || _v.Conn(surface, in.clearcoat_roughness)) {
      _warnings.push_back(_id + ": clearcoat textures are not representable in UsdPreviewSurface; factors only");
    }
    const float coat = _v.Get<float>(surface, in.clearcoat, 0.0f);
    if (coat != 0.0f) {
      s << "            float inputs:clearcoat = " << Num(coat) << "\n";
      s << "            float inputs:clearcoatRoughness = " << Num(_v.Get<float>(surface, in.clearcoat_roughness, 0.0f)) << "\n";
    }
    if (_v.Conn(surface, in.clearcoat_normal)) _warnings.push_back(_id + ": clearcoat normal map not representable in UsdPreviewSurface; dropped");
    // KHR_materials_sheen: UsdPreviewSurface has no sheen layer (the .mtlx output keeps it).
    if (_v.Conn(surface, in.sheen_color) || _v.Get<glm::vec3>(surface, in.sheen_color, glm::vec3(0.0f)) != glm::vec3(0.0f)) {
      _warnings.push_back(_id + ": KHR_materials_sheen (sheen_color, sheen_roughness) is not representable in UsdPreviewSurface; dropped");
    }
    // KHR_materials_anisotropy: nor an anisotropic lobe (the .mtlx output keeps it).
    if (_v.Conn(surface, in.anisotropy_strength) || _v.Get<float>(surface, in.anisotropy_strength, 0.0f) != 0.0f) {
      _warnings.push_back(_id + ": KHR_materials_anisotropy (anisotropy_strength, anisotropy_rotation) is not representable in UsdPreviewSurface; dropped");
    }
    // KHR_materials_iridescence: nor a thin film (the .mtlx output keeps it).
    if (_v.Conn(surface, in.iridescence) || _v.Get<float>(surface, in.iridescence, 0.0f) != 0.0f) {
      _warnings.push_back(_id + ": KHR_materials_iridescence (iridescence, iridescence_ior, iridescence_thickness) is not representable in UsdPreviewSurface; dropped");
    }
    // KHR_materials_transmission / _volume / _dispersion: UsdPreviewSurface's opacity is
    // coverage, not transmission, so nothing maps (the .mtlx output keeps them).
    if (_v.Conn(surface, in.transmission) || _v.Get<float>(surface, in.transmission, 0.0f) != 0.0f) {
      _warnings.push_back(_id + ": KHR_materials_transmission (transmission) and KHR_materials_volume (thickness, attenuation_color, "
                                "attenuation_distance) / KHR_materials_dispersion (dispersion) are not representable in UsdPreviewSurface; dropped");
    }
    if (_specularWorkflow) {
      const float q = (ior - 1.0f) / (ior + 1.0f);
      if (auto c = _v.Conn(surface, in.specular_color)) {
        // gltf_image_color3(factor) (KHR_materials_specular) or multiply_color3FA(in1 <-
        // gltf_colorimage(color), in2) (KHR_materials_pbrSpecularGlossiness): texel x factor.
        const MaterialNode* t = _v.Node(c->upstreamNode);
        PrimPath texPath = c->upstreamNode;
        glm::vec3 factor(1.0f);
        if (t && t->nodeTypeId == types.multiply_color3FA && !_v.Conn(*t, in.in2)) {
          factor = glm::vec3(_v.Get<float>(*t, in.in2, 1.0f));
          auto up = _v.Conn(*t, in.in1);
          t = up ? _v.Node(up->upstreamNode) : nullptr;
          if (up) texPath = up->upstreamNode;
          if (t && t->nodeTypeId == types.gltf_colorimage) factor *= glm::vec3(_v.Get<glm::vec4>(*t, in.color, glm::vec4(1.0f)));
          else t = nullptr;
        } else if (t && t->nodeTypeId == types.gltf_image_color3) {
          factor = _v.Get<glm::vec3>(*t, in.factor, glm::vec3(1.0f));
        } else {
          t = nullptr;
        }
        std::string tex;
        if (t) tex = Texture(texPath, *t, glm::vec4(factor * (q * q), 1.0f), glm::vec4(0.0f), "specular");
        if (!tex.empty()) s << "            color3f inputs:specularColor.connect = <" << tex << ".outputs:rgb>\n";
        else Unsupported("specular_color", c->upstreamNode);
        if (!tex.empty() && glm::any(glm::greaterThan(factor * (q * q), glm::vec3(1.0f + 1e-5f)))) {
          _warnings.push_back(_id + ": specularColor above 1 is not clamped by UsdUVTexture (glTF takes min(F0, 1))");
        }
      } else {
        const glm::vec3 f0 = glm::min(_v.Get<glm::vec3>(surface, in.specular_color, glm::vec3(1.0f)) * (q * q), glm::vec3(1.0f));
        s << "            color3f inputs:specularColor = " << Tuple(f0, 3) << "\n";
      }
    } else if (_v.Conn(surface, in.specular) || _v.Conn(surface, in.specular_color) || _v.Get<float>(surface, in.specular, 1.0f) != 1.0f ||
        _v.Get<glm::vec3>(surface, in.specular_color, glm::vec3(1.0f)) != glm::vec3(1.0f)) {
      _warnings.push_back(_id + ": KHR_materials_specular is not representable in UsdPreviewSurface's metallic workflow; dropped");
    }
    return Finish();
  }

  std::string Shaders() const { return _shaders.str(); }

 private:
  std::string Finish() {
    std::ostringstream o;
    o << "        def Shader \"PreviewSurface\"\n        {\n"
      << "            uniform token info:id = \"UsdPreviewSurface\"\n"
      << "            int inputs:useSpecularWorkflow = " << (_specularWorkflow ? 1 : 0) << "\n"
      << _surface.str() << "            token outputs:surface\n        }\n";
    return o.str();
  }

  void Unsupported(const std::string& input, const PrimPath& upstream) {
    const MaterialNode* n = _v.Node(upstream);
    _warnings.push_back(_id + ": input " + input + " comes from a " + (n ? n->nodeTypeId.GetString() : "missing") +
                        " network UsdPreviewSurface cannot express; left at its default");
  }

  // metallic/roughness chain: multiply_float(in1 <- extract_vector3(in <- image, index), in2 factor).
  std::string ChannelChain(const PrimPath& p) {
    const auto& in = NodeInputTokens();
    const auto& types = NodeTypeTokens();
    const MaterialNode* mul = _v.Node(p);
    if (!mul || mul->nodeTypeId != types.multiply_float) return {};
    auto exC = _v.Conn(*mul, in.in1);
    const MaterialNode* ex = exC ? _v.Node(exC->upstreamNode) : nullptr;
    if (!ex || ex->nodeTypeId != types.extract_vector3) return {};
    auto imgC = _v.Conn(*ex, in.in);
    const MaterialNode* img = imgC ? _v.Node(imgC->upstreamNode) : nullptr;
    if (!img || img->nodeTypeId != types.gltf_image_vector3) return {};
    const int index = std::clamp(_v.Get<int>(*ex, in.index, 0), 0, 2);
    const float factor = _v.Get<float>(*mul, in.in2, 1.0f);
    glm::vec4 scale(1.0f);
    scale[index] = factor;
    const std::string tex = Texture(imgC->upstreamNode, *img, scale, glm::vec4(0.0f), index == 2 ? "metallic" : "roughness");
    if (tex.empty()) return {};
    return tex + ".outputs:" + "rgb"[index];
  }

  // roughness = 1 - glossiness: subtract_float(in1 = 1, in2 <- gltf_colorimage(color).outa)
  // (KHR_materials_pbrSpecularGlossiness), a texture's A scaled by -factor, biased by 1.
  std::string GlossinessChain(const PrimPath& p) {
    const auto& in = NodeInputTokens();
    const auto& types = NodeTypeTokens();
    const MaterialNode* sub = _v.Node(p);
    if (!sub || sub->nodeTypeId != types.subtract_float || _v.Conn(*sub, in.in1) || _v.Get<float>(*sub, in.in1, 0.0f) != 1.0f) return {};
    auto imgC = _v.Conn(*sub, in.in2);
    const MaterialNode* img = imgC ? _v.Node(imgC->upstreamNode) : nullptr;
    if (!img || img->nodeTypeId != types.gltf_colorimage || imgC->upstreamOutputName != in.outa) return {};
    const float glossiness = _v.Get<glm::vec4>(*img, in.color, glm::vec4(1.0f)).a;
    const std::string tex = Texture(imgC->upstreamNode, *img, {1, 1, 1, -glossiness}, {0, 0, 0, 1}, "roughness");
    return tex.empty() ? std::string() : tex + ".outputs:a";
  }

  // A UsdUVTexture (with its primvar reader and UsdTransform2d) for a glTF texture node.
  std::string Texture(const PrimPath& nodePath, const MaterialNode& n, glm::vec4 scale, glm::vec4 bias, const char* use = nullptr) {
    const auto& in = NodeInputTokens();
    const Value* file = _v.Param(n, in.file);
    PrimPath texture;
    if (file) {
      if (auto* p = ValueGet<PrimPath>(*file)) texture = *p;
    }
    if (texture.IsEmpty()) return {};
    const std::string rel = _files.FileFor(texture);
    if (rel.empty()) return {};
    const std::string name = nodePath.GetName().GetString() + (use ? std::string("_") + use : std::string());
    const std::string path = _path + "/" + name;
    const int set = _v.Get<int>(n, in.uvindex, 0);
    const std::string reader = _path + "/st" + std::to_string(set) + "Reader";
    if (!_readers.count(reader)) {
      _readers.insert(reader);
      _shaders << "        def Shader \"st" << set << "Reader\"\n        {\n"
               << "            uniform token info:id = \"UsdPrimvarReader_float2\"\n"
               << "            string inputs:varname = " << Quote(set == 0 ? "st" : "st" + std::to_string(set)) << "\n"
               << "            float2 outputs:result\n        }\n";
    }
    std::string st = reader + ".outputs:result";
    // KHR_texture_transform (stored as place2d: pivot (0,1), scale 1/s, rotate -deg(r),
    // offset (-o.x, o.y), SRT) -> UsdTransform2d in USD's st space (t' = 1 - t):
    // rotation -deg(r), scale s, translation (o.x - s.y sin r, 1 - o.y - s.y cos r).
    if (_v.Param(n, in.scale) || _v.Param(n, in.rotate) || _v.Param(n, in.offset)) {
      const glm::vec2 pivot = _v.Get<glm::vec2>(n, in.pivot, glm::vec2(0.0f, 1.0f));
      const int order = _v.Get<int>(n, in.operationorder, 1);
      if (pivot != glm::vec2(0.0f, 1.0f) || order != 0) {
        _warnings.push_back(_id + ": texture placement of " + nodePath.GetName().GetString() + " is not a KHR_texture_transform; dropped");
      } else {
        const glm::vec2 sInv = _v.Get<glm::vec2>(n, in.scale, glm::vec2(1.0f));
        const glm::vec2 s(1.0f / sInv.x, 1.0f / sInv.y);
        const double r = -double(_v.Get<float>(n, in.rotate, 0.0f)) * M_PI / 180.0;
        const glm::vec2 off = _v.Get<glm::vec2>(n, in.offset, glm::vec2(0.0f));
        const glm::dvec2 o(-off.x, off.y);
        const glm::dvec2 translation(o.x - s.y * std::sin(r), 1.0 - o.y - s.y * std::cos(r));
        const std::string xf = path + "_transform";
        _shaders << "        def Shader \"" << name << "_transform\"\n        {\n"
                 << "            uniform token info:id = \"UsdTransform2d\"\n"
                 << "            float2 inputs:in.connect = <" << st << ">\n"
                 << "            float inputs:rotation = " << Num(-r * 180.0 / M_PI) << "\n"
                 << "            float2 inputs:scale = " << Tuple(s, 2) << "\n"
                 << "            float2 inputs:translation = " << Tuple(translation, 2) << "\n"
                 << "            float2 outputs:result\n        }\n";
        st = xf + ".outputs:result";
      }
    }
    auto wrap = [&](const Token& t) {
      const std::string m = _v.Get<std::string>(n, t, "periodic");
      return m == "clamp" ? "clamp" : m == "mirror" ? "mirror" : "repeat";
    };
    const std::string cs = _v.Get<std::string>(n, in.colorspace, "srgb_texture");
    _shaders << "        def Shader \"" << name << "\"\n        {\n"
             << "            uniform token info:id = \"UsdUVTexture\"\n"
             << "            asset inputs:file = @" << rel << "@\n"
             << "            float2 inputs:st.connect = <" << st << ">\n"
             << "            token inputs:wrapS = \"" << wrap(in.uaddressmode) << "\"\n"
             << "            token inputs:wrapT = \"" << wrap(in.vaddressmode) << "\"\n"
             << "            token inputs:sourceColorSpace = \"" << (cs == "raw" ? "raw" : "sRGB") << "\"\n"
             << "            float4 inputs:scale = " << Tuple(scale, 4) << "\n"
             << "            float4 inputs:bias = " << Tuple(bias, 4) << "\n"
             << "            float4 inputs:fallback = (1, 1, 1, 1)\n"
             << "            float outputs:r\n            float outputs:g\n            float outputs:b\n            float outputs:a\n"
             << "            float3 outputs:rgb\n        }\n";
    if (_v.Get<std::string>(n, in.filtertype, "linear") == "closest") {
      _warnings.push_back(_id + ": nearest filtering of " + nodePath.GetName().GetString() + " is not representable in UsdUVTexture");
    }
    return path;
  }

  const NetView& _v;
  std::string _path;
  TextureFiles& _files;
  std::vector<std::string>& _warnings;
  std::string _id;
  std::ostringstream _surface, _shaders;
  bool _specularWorkflow = false;
  std::set<std::string> _readers;
};

// --- USD ASCII -----------------------------------------------------------------------------

std::string UsdPath(const PrimPath& p) { return "/Root" + p.GetString(); }

std::string Matrix(const glm::dmat4& m) {
  std::string s = "(";
  for (int c = 0; c < 4; ++c) s += std::string(c ? ", " : "") + Tuple(m[c], 4);  // USD rows = glm columns
  return s + ")";
}

// The prims to write, as a tree: each path is linked to its parent once (linking stops at
// the first ancestor already linked), so building it is linear in the number of prims,
// whatever the depth. Children keep their first-seen order.
struct Tree {
  std::unordered_map<PrimPath, std::vector<PrimPath>> children;
  std::unordered_map<PrimPath, Token> leafType;  // rprims, cameras, lights
  std::unordered_set<PrimPath> linked;
  std::vector<PrimPath> tops;  // the root's children
  void Add(const PrimPath& p, const Token& type) {
    leafType[p] = type;
    for (PrimPath child = p; !child.GetParent().IsEmpty(); child = child.GetParent()) {
      if (!linked.insert(child).second) break;
      if (child.GetParent() == PrimPath::AbsoluteRoot()) {
        tops.push_back(child);
        break;
      }
      children[child.GetParent()].push_back(child);
    }
  }
};

class UsdWriter {
 public:
  UsdWriter(SceneDelegate& scene, const RenderIndex& index, TextureFiles& files, ConversionReport& report)
      : _scene(scene), _index(index), _files(files), _report(report) {}

  std::string Write() {
    const auto& t = PrimTypeTokens();
    Tree tree;
    for (const PrimPath& id : _index.GetRprimIds()) tree.Add(id, _index.GetRprimType(id));
    for (const PrimPath& id : _index.GetSprimIds(t.camera)) tree.Add(id, t.camera);
    for (const PrimPath& id : _index.GetSprimIds(t.light)) tree.Add(id, t.light);
    std::ostringstream o;
    o << "#usda 1.0\n(\n    defaultPrim = \"Root\"\n    metersPerUnit = 1\n    upAxis = \"Y\"\n"
      << "    doc = \"Converted by hdgltf from a glTF scene\"\n)\n\n"
      << "def Xform \"Root\"\n{\n";
    std::vector<PrimPath> tops;
    for (const PrimPath& top : tree.tops) {
      if (tree.children.count(top)) tops.push_back(top);  // transform nodes only, as before
    }
    std::sort(tops.begin(), tops.end());
    for (const PrimPath& top : tops) WritePrim(o, tree, top);
    WriteMaterials(o);
    o << "}\n";
    return o.str();
  }

 private:
  // Nesting deeper than 8 levels is not indented further (the braces carry the structure):
  // the text stays linear in the number of prims for any depth.
  static std::string Indent(int depth) { return std::string(std::size_t(std::min(depth, 8)) * 4, ' '); }

  // Depth-first with an explicit stack: a prim, its children's subtrees, then its brace.
  void WritePrim(std::ostringstream& o, const Tree& tree, const PrimPath& top) {
    const auto& t = PrimTypeTokens();
    struct Item {
      PrimPath p;
      glm::dmat4 parentWorld;
      int depth;
      bool close;
    };
    std::vector<Item> stack{{top, glm::dmat4(1.0), 1, false}};
    while (!stack.empty()) {
      const Item item = stack.back();
      stack.pop_back();
      const PrimPath& p = item.p;
      const int depth = item.depth;
      const std::string in = Indent(depth);
      if (item.close) {
        o << in << "}\n";
        continue;
      }
      auto leaf = tree.leafType.find(p);
      const Token type = leaf == tree.leafType.end() ? Token() : leaf->second;
      if (type == t.mesh) {
        WriteMesh(o, p, depth);
        continue;
      }
      if (type == t.points || type == t.basisCurves) {
        WriteCurvesOrPoints(o, p, type == t.points, depth);
        continue;
      }
      if (type == t.camera) {
        WriteCamera(o, p, depth);
        continue;
      }
      if (type == t.light) {
        WriteLight(o, p, depth);
        continue;
      }
      // A transform node.
      const glm::dmat4 world = _scene.GetTransform(p);
      const glm::dmat4 local = glm::inverse(item.parentWorld) * world;
      o << in << "def Xform \"" << p.GetName().GetString() << "\"\n" << in << "{\n";
      if (local != glm::dmat4(1.0)) {
        o << in << "    matrix4d xformOp:transform = " << Matrix(local) << "\n"
          << in << "    uniform token[] xformOpOrder = [\"xformOp:transform\"]\n";
      }
      stack.push_back({p, world, depth, true});
      if (auto it = tree.children.find(p); it != tree.children.end()) {
        for (auto c = it->second.rbegin(); c != it->second.rend(); ++c) stack.push_back({*c, world, depth + 1, false});
      }
    }
  }

  void Primvars(std::ostringstream& o, const PrimPath& id, const std::string& in, bool flipSt) {
    const auto& pv = PrimvarTokens();
    const Token sets[4] = {pv.st0, pv.st1, pv.st2, pv.st3};
    for (int s = 0; s < 4; ++s) {
      auto st = ValueGetOr(_scene.Get(id, sets[s]), ValueArray<glm::vec2>());
      if (st.empty()) continue;
      std::vector<glm::vec2> flipped(st.begin(), st.end());
      if (flipSt) {
        for (auto& uv : flipped) uv.y = 1.0f - uv.y;  // glTF (0,0) top-left -> USD bottom-left
      }
      o << in << "texCoord2f[] primvars:" << (s == 0 ? "st" : "st" + std::to_string(s)) << " = "
        << Array(ValueArray<glm::vec2>(std::move(flipped)), 2) << " (\n" << in << "    interpolation = \"vertex\"\n" << in << ")\n";
    }
    auto color = ValueGetOr(_scene.Get(id, pv.color0), ValueArray<glm::vec4>());
    if (!color.empty()) {
      std::vector<glm::vec3> rgb;
      std::vector<float> a;
      for (const auto& c : color) {
        rgb.push_back(glm::vec3(c));
        a.push_back(c.a);
      }
      o << in << "color3f[] primvars:displayColor = " << Array(ValueArray<glm::vec3>(std::move(rgb)), 3) << " (\n"
        << in << "    interpolation = \"vertex\"\n" << in << ")\n";
      std::string alpha = "[";
      for (std::size_t i = 0; i < a.size(); ++i) alpha += (i ? ", " : "") + Num(a[i]);
      o << in << "float[] primvars:displayOpacity = " << alpha << "] (\n" << in << "    interpolation = \"vertex\"\n" << in << ")\n";
      const PrimPath mat = _scene.GetMaterialId(id);
      _report.warnings.push_back(id.GetString() + ": COLOR_0 written as displayColor/displayOpacity; UsdPreviewSurface does not multiply it into " +
                                 mat.GetString());
    }
  }

  void Binding(std::ostringstream& o, const PrimPath& id, const std::string& in) {
    const PrimPath mat = _scene.GetMaterialId(id);
    if (!mat.IsEmpty()) {
      _usedMaterials.insert(mat);
      o << in << "rel material:binding = <" << UsdPath(mat) << ">\n";
    }
    if (!_scene.GetVisible(id)) o << in << "token visibility = \"invisible\"\n";
  }

  void WriteMesh(std::ostringstream& o, const PrimPath& id, int depth) {
    const std::string in = Indent(depth), in1 = Indent(depth + 1);
    const auto& pv = PrimvarTokens();
    const MeshTopology topo = _scene.GetMeshTopology(id);
    const auto points = ValueGetOr(_scene.Get(id, pv.points), ValueArray<glm::vec3>());
    const auto normals = ValueGetOr(_scene.Get(id, pv.normals), ValueArray<glm::vec3>());
    const Range3d ext = _scene.GetExtent(id);
    o << in << "def Mesh \"" << id.GetName().GetString() << "\" (\n" << in << "    prepend apiSchemas = [\"MaterialBindingAPI\"]\n" << in << ")\n" << in << "{\n";
    o << in1 << "uniform bool doubleSided = " << (_scene.GetDoubleSided(id) ? 1 : 0) << "\n";
    if (!ext.IsEmpty()) o << in1 << "float3[] extent = [" << Tuple(ext.min, 3) << ", " << Tuple(ext.max, 3) << "]\n";
    o << in1 << "int[] faceVertexCounts = " << IntArray(topo.faceVertexCounts) << "\n";
    o << in1 << "int[] faceVertexIndices = " << IntArray(topo.faceVertexIndices) << "\n";
    if (!topo.holeIndices.empty()) o << in1 << "int[] holeIndices = " << IntArray(topo.holeIndices) << "\n";
    Binding(o, id, in1);
    if (!normals.empty()) o << in1 << "normal3f[] normals = " << Array(normals, 3) << " (\n" << in1 << "    interpolation = \"vertex\"\n" << in1 << ")\n";
    // glTF winding is counter-clockwise in the mesh's own space; a mirroring transform is the
    // Xform's business (USD renderers flip culling for negative determinants themselves).
    o << in1 << "uniform token orientation = \"rightHanded\"\n";
    o << in1 << "point3f[] points = " << Array(points, 3) << "\n";
    Primvars(o, id, in1, true);
    const char* scheme = topo.scheme == SubdivisionScheme::CatmullClark ? "catmullClark"
                         : topo.scheme == SubdivisionScheme::Loop       ? "loop"
                         : topo.scheme == SubdivisionScheme::Bilinear   ? "bilinear" : "none";
    o << in1 << "uniform token subdivisionScheme = \"" << scheme << "\"\n";
    const SubdivTags& tags = topo.subdivTags;
    if (!tags.creaseIndices.empty()) {
      o << in1 << "int[] creaseIndices = " << IntArray(tags.creaseIndices) << "\n"
        << in1 << "int[] creaseLengths = " << IntArray(tags.creaseLengths) << "\n";
      std::string w = "[";
      for (std::size_t i = 0; i < tags.creaseWeights.size(); ++i) w += (i ? ", " : "") + Num(tags.creaseWeights[i]);
      o << in1 << "float[] creaseSharpnesses = " << w << "]\n";
    }
    if (!tags.cornerIndices.empty()) {
      o << in1 << "int[] cornerIndices = " << IntArray(tags.cornerIndices) << "\n";
      std::string w = "[";
      for (std::size_t i = 0; i < tags.cornerWeights.size(); ++i) w += (i ? ", " : "") + Num(tags.cornerWeights[i]);
      o << in1 << "float[] cornerSharpnesses = " << w << "]\n";
    }
    o << in << "}\n";
  }

  void WriteCurvesOrPoints(std::ostringstream& o, const PrimPath& id, bool isPoints, int depth) {
    const std::string in = Indent(depth), in1 = Indent(depth + 1);
    const auto& pv = PrimvarTokens();
    auto points = ValueGetOr(_scene.Get(id, pv.points), ValueArray<glm::vec3>());
    o << in << "def " << (isPoints ? "Points" : "BasisCurves") << " \"" << id.GetName().GetString() << "\" (\n" << in
      << "    prepend apiSchemas = [\"MaterialBindingAPI\"]\n" << in << ")\n" << in << "{\n";
    Binding(o, id, in1);
    if (isPoints) {
      o << in1 << "point3f[] points = " << Array(points, 3) << "\n";
      Primvars(o, id, in1, true);
    } else {
      // BasisCurves have no index buffer: each segment/strip/loop gets its own vertices.
      const BasisCurvesTopology c = _scene.GetBasisCurvesTopology(id);
      const std::vector<std::uint32_t> seg = c.LineSegments(points.size());
      std::vector<glm::vec3> p;
      std::vector<int> counts;
      if (c.wrap == BasisCurvesTopology::Wrap::Segmented) {
        for (std::size_t i = 0; i + 1 < seg.size(); i += 2) {
          p.push_back(points[seg[i]]);
          p.push_back(points[seg[i + 1]]);
          counts.push_back(2);
        }
      } else {
        std::size_t start = 0;
        for (int n : c.curveVertexCounts) {
          int added = 0;
          for (int k = 0; k < n; ++k) {
            const std::size_t idx = c.curveIndices.empty() ? start + k : (start + k < c.curveIndices.size() ? std::size_t(c.curveIndices[start + k]) : points.size());
            if (idx < points.size()) {
              p.push_back(points[idx]);
              ++added;
            }
          }
          if (added) counts.push_back(added);
          start += std::size_t(std::max(n, 0));
        }
      }
      o << in1 << "int[] curveVertexCounts = " << IntArray(counts) << "\n";
      o << in1 << "point3f[] points = " << Array(ValueArray<glm::vec3>(std::move(p)), 3) << "\n";
      o << in1 << "uniform token type = \"linear\"\n";
      o << in1 << "uniform token wrap = \"" << (c.wrap == BasisCurvesTopology::Wrap::Periodic ? "periodic" : "nonperiodic") << "\"\n";
      if (!ValueGetOr(_scene.Get(id, pv.color0), ValueArray<glm::vec4>()).empty() ||
          !ValueGetOr(_scene.Get(id, pv.st0), ValueArray<glm::vec2>()).empty()) {
        _report.warnings.push_back(id.GetString() + ": per-vertex primvars of lines are not written (vertices re-laid per curve)");
      }
    }
    o << in1 << "float[] widths = [0.01] (\n" << in1 << "    interpolation = \"constant\"\n" << in1 << ")\n";
    o << in << "}\n";
  }

  void WriteCamera(std::ostringstream& o, const PrimPath& id, int depth) {
    const std::string in = Indent(depth), in1 = Indent(depth + 1);
    const auto& c = CameraTokens();
    const bool ortho = ValueGetOr(_scene.GetCameraParamValue(id, c.projection), Token()) == c.orthographic;
    const double znear = AsDouble(_scene.GetCameraParamValue(id, c.znear), 0.1);
    double zfar = AsDouble(_scene.GetCameraParamValue(id, c.zfar), 0.0);
    if (zfar <= 0.0) zfar = 1e6;  // glTF: infinite
    o << in << "def Camera \"" << id.GetName().GetString() << "\"\n" << in << "{\n";
    o << in1 << "float2 clippingRange = (" << Num(znear) << ", " << Num(zfar) << ")\n";
    if (ortho) {
      // Orthographic apertures are in tenths of a scene unit.
      o << in1 << "float horizontalAperture = " << Num(20.0 * AsDouble(_scene.GetCameraParamValue(id, c.xmag), 1.0)) << "\n"
        << in1 << "float verticalAperture = " << Num(20.0 * AsDouble(_scene.GetCameraParamValue(id, c.ymag), 1.0)) << "\n"
        << in1 << "token projection = \"orthographic\"\n";
    } else {
      const double yfov = AsDouble(_scene.GetCameraParamValue(id, c.yfov), 0.8);
      double aspect = AsDouble(_scene.GetCameraParamValue(id, c.aspectRatio), 0.0);
      if (aspect <= 0.0) aspect = 16.0 / 9.0;  // glTF: the viewport's; a common default
      const double focal = 50.0, vertical = 2.0 * focal * std::tan(yfov / 2.0);
      o << in1 << "float focalLength = " << Num(focal) << "\n"
        << in1 << "float horizontalAperture = " << Num(vertical * aspect) << "\n"
        << in1 << "float verticalAperture = " << Num(vertical) << "\n"
        << in1 << "token projection = \"perspective\"\n";
    }
    o << in << "}\n";
  }

  void WriteLight(std::ostringstream& o, const PrimPath& id, int depth) {
    const std::string in = Indent(depth), in1 = Indent(depth + 1);
    const auto& l = LightTokens();
    const Token type = ValueGetOr(_scene.GetLightParamValue(id, l.lightType), l.directional);
    const glm::vec3 color = ValueGetOr(_scene.GetLightParamValue(id, l.color), glm::vec3(1.0f));
    const double intensity = AsDouble(_scene.GetLightParamValue(id, l.intensity), 1.0);
    const double range = AsDouble(_scene.GetLightParamValue(id, l.range), 0.0);
    if (type == l.directional) {
      o << in << "def DistantLight \"" << id.GetName().GetString() << "\"\n" << in << "{\n" << in1 << "float inputs:angle = 0\n";
    } else {
      o << in << "def SphereLight \"" << id.GetName().GetString() << "\"" << (type == l.spot ? " (\n" + in + "    prepend apiSchemas = [\"ShapingAPI\"]\n" + in + ")" : "")
        << "\n" << in << "{\n" << in1 << "float inputs:radius = 0\n" << in1 << "bool treatAsPoint = 1\n";
      if (type == l.spot) {
        const double outer = AsDouble(_scene.GetLightParamValue(id, l.outerConeAngle), M_PI / 4);
        const double inner = AsDouble(_scene.GetLightParamValue(id, l.innerConeAngle), 0.0);
        o << in1 << "float inputs:shaping:cone:angle = " << Num(outer * 180.0 / M_PI) << "\n"
          << in1 << "float inputs:shaping:cone:softness = " << Num(outer > 0 ? (outer - inner) / outer : 0.0) << "\n";
      }
      if (range > 0.0) _report.warnings.push_back(id.GetString() + ": light range " + Num(range) + " is not representable in UsdLux; dropped");
    }
    // glTF intensity (candela for point/spot, lux for directional) is written unchanged:
    // see docs/materials.md for the convention.
    o << in1 << "color3f inputs:color = " << Tuple(color, 3) << "\n" << in1 << "float inputs:intensity = " << Num(intensity) << "\n";
    o << in << "}\n";
  }

  void WriteMaterials(std::ostringstream& o) {
    if (_usedMaterials.empty()) return;
    o << "    def Scope \"Materials\"\n    {\n";
    for (const PrimPath& id : _usedMaterials) {
      const MaterialNetwork net = _scene.GetMaterialResource(id);
      const NetView view{net};
      const auto& terms = MaterialTerminalTokens();
      auto t = net.terminals.find(terms.surface);
      const MaterialNode* surface = t == net.terminals.end() ? nullptr : view.Node(t->second.upstreamNode);
      const std::string usd = UsdPath(id);
      o << "        def Material \"" << id.GetName().GetString() << "\"\n        {\n"
        << "            token outputs:surface.connect = <" << usd << "/PreviewSurface.outputs:surface>\n";
      UsdMaterialWriter w(view, usd, _files, _report.warnings, id.GetString());
      std::string body;
      if (surface && surface->nodeTypeId == NodeTypeTokens().gltf_pbr) {
        body = w.Write(*surface);
      } else {
        _report.warnings.push_back(id.GetString() + ": surface " + (surface ? surface->nodeTypeId.GetString() : "missing") +
                                   " is not gltf_pbr; written as a default UsdPreviewSurface");
        MaterialNode empty;
        empty.nodeTypeId = NodeTypeTokens().gltf_pbr;
        body = w.Write(empty);
      }
      // Shader prims are nested one level deeper than the material's own lines.
      auto indent = [](const std::string& text) {
        std::string out;
        std::istringstream in(text);
        for (std::string line; std::getline(in, line);) out += "    " + line + "\n";
        return out;
      };
      o << indent(body) << indent(w.Shaders()) << "        }\n";
    }
    o << "    }\n";
  }

  SceneDelegate& _scene;
  const RenderIndex& _index;
  TextureFiles& _files;
  ConversionReport& _report;
  std::set<PrimPath> _usedMaterials;
};

}  // namespace

std::string WriteUsda(SceneDelegate& scene, const RenderIndex& index, TextureFiles& files, ConversionReport& report) {
  return UsdWriter(scene, index, files, report).Write();
}

}  // namespace hdgltf::cli
