#include "convert.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <optional>
#include <set>
#include <sstream>

#include <glm/gtc/matrix_inverse.hpp>
#include <nlohmann/json.hpp>
#include <OpenImageIO/imageio.h>

#include "hdgltf/schema/nodeRegistry.h"
#include "hdgltf/schema/pluginRegistry.h"
#include "hdgltf/schema/tokens.h"
#include "batch.h"
#include "recordingDelegate.h"

namespace hdgltf::cli {
namespace fs = std::filesystem;
using json = nlohmann::json;

namespace {

std::string Num(double v) {
  if (!std::isfinite(v)) v = 0.0;
  char b[32];
  std::snprintf(b, sizeof b, "%.9g", v);
  return b;
}
double AsDouble(const Value& v, double fallback) {
  if (auto* d = ValueGet<double>(v)) return *d;
  if (auto* f = ValueGet<float>(v)) return *f;
  if (auto* i = ValueGet<int>(v)) return *i;
  return fallback;
}
std::string Quote(const std::string& s) {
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
std::string IntArray(const std::vector<int>& a) {
  std::string s = "[";
  for (std::size_t i = 0; i < a.size(); ++i) s += (i ? ", " : "") + std::to_string(a[i]);
  return s + "]";
}

// The scene's textures, written once each beside the output.
class TextureFiles {
 public:
  TextureFiles(SceneDelegate& scene, fs::path dir, std::string relDir, ConversionReport& report)
      : _scene(scene), _dir(std::move(dir)), _rel(std::move(relDir)), _report(report) {}

  /// Relative path of texture bprim `tex`'s image, written on first use; empty on failure.
  std::string FileFor(const PrimPath& tex) {
    if (auto it = _done.find(tex); it != _done.end()) return it->second;
    std::string& rel = _done[tex];
    const auto& tt = TextureTokens();
    // Bprims are per (image, color space): "image3_raw" and "image3_srgb_texture" share a file.
    std::string stem = tex.GetName().GetString();
    if (auto u = stem.rfind("_raw"); u != std::string::npos && u + 4 == stem.size()) stem.resize(u);
    if (auto u = stem.rfind("_srgb_texture"); u != std::string::npos && u + 13 == stem.size()) stem.resize(u);
    std::error_code ec;
    fs::create_directories(_dir, ec);
    const std::string source = ValueGetOr(_scene.Get(tex, tt.sourcePath), std::string());
    if (!source.empty() && fs::is_regular_file(source, ec)) {
      const fs::path target = _dir / (stem + fs::path(source).extension().string());
      if (!_written.count(target.string())) {
        fs::copy_file(source, target, fs::copy_options::overwrite_existing, ec);
        if (ec) {
          _report.warnings.push_back(tex.GetString() + ": cannot copy " + source + ": " + ec.message());
          return rel;
        }
        _written.insert(target.string());
        _report.files.push_back(target.string());
      }
      rel = _rel + "/" + target.filename().string();
      return rel;
    }
    // Embedded (GLB chunk or data: URI): write the decoded pixels, as stored (no conversion).
    const Value decoded = _scene.Get(tex, tt.image);  // keeps the image alive while writing
    auto* img = ValueGet<std::shared_ptr<const ImageData>>(decoded);
    if (!img || !*img) {
      _report.warnings.push_back(tex.GetString() + ": image could not be decoded; not written");
      return rel;
    }
    const ImageData& d = **img;
    const bool isFloat = d.format == ImageData::Format::Float32;
    const fs::path target = _dir / (stem + (isFloat ? ".exr" : ".png"));
    if (!_written.count(target.string())) {
      OIIO::ImageSpec spec(d.width, d.height, d.channels,
                           d.format == ImageData::Format::UInt8 ? OIIO::TypeDesc::UINT8
                           : d.format == ImageData::Format::UInt16 ? OIIO::TypeDesc::UINT16 : OIIO::TypeDesc::FLOAT);
      spec.attribute("oiio:UnassociatedAlpha", 1);  // glTF alpha is straight
      auto out = OIIO::ImageOutput::create(target.string());
      if (!out || !out->open(target.string(), spec) || !out->write_image(spec.format, d.pixels.data())) {
        _report.warnings.push_back(tex.GetString() + ": cannot write " + target.string());
        return rel;
      }
      out->close();
      _written.insert(target.string());
      _report.files.push_back(target.string());
    }
    rel = _rel + "/" + target.filename().string();
    return rel;
  }

 private:
  SceneDelegate& _scene;
  fs::path _dir;
  std::string _rel;
  ConversionReport& _report;
  std::map<PrimPath, std::string> _done;
  std::set<std::string> _written;
};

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
    if (unlit) {
      s << "            color3f inputs:diffuseColor = (0, 0, 0)\n";
      _warnings.push_back(_id + ": KHR_materials_unlit written as emissiveColor = base color, diffuseColor = 0");
    }
    if (auto c = _v.Conn(surface, in.base_color)) {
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
    } else {
      s << "            color3f inputs:" << colorInput << " = " << Tuple(_v.Get<glm::vec3>(surface, in.base_color, glm::vec3(1.0f)), 3) << "\n";
    }
    if (alphaMode != 0 && !opacityConnected) s << "            float inputs:opacity = " << Num(_v.Get<float>(surface, in.alpha, 1.0f)) << "\n";
    if (alphaMode == 1) s << "            float inputs:opacityThreshold = " << Num(_v.Get<float>(surface, in.alpha_cutoff, 0.5f)) << "\n";
    if (unlit) return Finish();

    // Metallic and roughness: constants, or image -> extract(index) -> multiply(factor).
    for (const auto& [input, name] : {std::pair{in.metallic, "metallic"}, std::pair{in.roughness, "roughness"}}) {
      if (auto c = _v.Conn(surface, input)) {
        const std::string out = ChannelChain(c->upstreamNode);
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
    if (_v.Conn(surface, in.specular) || _v.Conn(surface, in.specular_color) || _v.Get<float>(surface, in.specular, 1.0f) != 1.0f ||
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
      << "            int inputs:useSpecularWorkflow = 0\n"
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
  std::set<std::string> _readers;
};

// --- USD ASCII -----------------------------------------------------------------------------

std::string UsdPath(const PrimPath& p) { return "/Root" + p.GetString(); }

std::string Matrix(const glm::dmat4& m) {
  std::string s = "(";
  for (int c = 0; c < 4; ++c) s += std::string(c ? ", " : "") + Tuple(m[c], 4);  // USD rows = glm columns
  return s + ")";
}

struct Tree {
  std::map<PrimPath, std::vector<PrimPath>> children;
  std::map<PrimPath, Token> leafType;  // rprims, cameras, lights
  void Add(const PrimPath& p, const Token& type) {
    leafType[p] = type;
    PrimPath child = p;
    while (!child.GetParent().IsEmpty() && child.GetParent() != PrimPath::AbsoluteRoot()) {
      auto& kids = children[child.GetParent()];
      if (std::find(kids.begin(), kids.end(), child) == kids.end()) kids.push_back(child);
      child = child.GetParent();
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
    for (const auto& [parent, kids] : tree.children) {
      if (parent.GetParent() == PrimPath::AbsoluteRoot()) tops.push_back(parent);
    }
    for (const PrimPath& top : tops) WritePrim(o, tree, top, glm::dmat4(1.0), 1);
    WriteMaterials(o);
    o << "}\n";
    return o.str();
  }

 private:
  static std::string Indent(int depth) { return std::string(std::size_t(depth) * 4, ' '); }

  void WritePrim(std::ostringstream& o, const Tree& tree, const PrimPath& p, const glm::dmat4& parentWorld, int depth) {
    const auto& t = PrimTypeTokens();
    const std::string in = Indent(depth);
    auto leaf = tree.leafType.find(p);
    const Token type = leaf == tree.leafType.end() ? Token() : leaf->second;
    if (type == t.mesh) return WriteMesh(o, p, depth);
    if (type == t.points || type == t.basisCurves) return WriteCurvesOrPoints(o, p, type == t.points, depth);
    if (type == t.camera) return WriteCamera(o, p, depth);
    if (type == t.light) return WriteLight(o, p, depth);
    // A transform node.
    const glm::dmat4 world = _scene.GetTransform(p);
    const glm::dmat4 local = glm::inverse(parentWorld) * world;
    o << in << "def Xform \"" << p.GetName().GetString() << "\"\n" << in << "{\n";
    if (local != glm::dmat4(1.0)) {
      o << in << "    matrix4d xformOp:transform = " << Matrix(local) << "\n"
        << in << "    uniform token[] xformOpOrder = [\"xformOp:transform\"]\n";
    }
    if (auto it = tree.children.find(p); it != tree.children.end()) {
      for (const PrimPath& c : it->second) WritePrim(o, tree, c, world, depth + 1);
    }
    o << in << "}\n";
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

// --- MaterialX ------------------------------------------------------------------------------

std::string MtlxValue(const Value& v) {
  if (auto* s = ValueGet<std::string>(v)) return *s;
  if (auto* t = ValueGet<Token>(v)) return t->GetString();
  if (auto* b = ValueGet<bool>(v)) return *b ? "true" : "false";
  if (auto* i = ValueGet<int>(v)) return std::to_string(*i);
  if (auto* f = ValueGet<float>(v)) return Num(*f);
  if (auto* d = ValueGet<double>(v)) return Num(*d);
  auto join = [](const float* p, int n) {
    std::string s;
    for (int i = 0; i < n; ++i) s += (i ? ", " : "") + Num(p[i]);
    return s;
  };
  if (auto* v2 = ValueGet<glm::vec2>(v)) return join(&v2->x, 2);
  if (auto* v3 = ValueGet<glm::vec3>(v)) return join(&v3->x, 3);
  if (auto* v4 = ValueGet<glm::vec4>(v)) return join(&v4->x, 4);
  return {};
}
std::string XmlEscape(const std::string& s) {
  std::string o;
  for (char c : s) {
    switch (c) {
      case '&': o += "&amp;"; break;
      case '<': o += "&lt;"; break;
      case '>': o += "&gt;"; break;
      case '"': o += "&quot;"; break;
      default: o += c;
    }
  }
  return o;
}
std::string MtlxName(const PrimPath& material, const PrimPath& node) { return material.GetName().GetString() + "_" + node.GetName().GetString(); }

std::string WriteMtlx(SceneDelegate& scene, const RenderIndex& index, TextureFiles& files, ConversionReport& report) {
  const NodeRegistry& reg = NodeRegistry::GetBuiltin();
  std::ostringstream o;
  o << "<?xml version=\"1.0\"?>\n<materialx version=\"1.38\" colorspace=\"lin_rec709\">\n";
  for (const PrimPath& id : index.GetSprimIds(PrimTypeTokens().material)) {
    const MaterialNetwork net = scene.GetMaterialResource(id);
    std::string surfaceName;
    for (const auto& [path, node] : net.nodes) {
      const NodeDefinition* def = reg.Find(node.nodeTypeId);
      if (!def || def->mtlxCategory.empty()) {
        report.warnings.push_back(id.GetString() + ": node " + path.GetName().GetString() + " (" + node.nodeTypeId.GetString() +
                                  ") has no MaterialX equivalent; dropped");
        continue;
      }
      const std::string name = MtlxName(id, path);
      o << "  <" << def->mtlxCategory << " name=\"" << XmlEscape(name) << "\" type=\"" << def->mtlxType << "\">\n";
      for (const NodeInputDef& in : def->inputs) {
        const std::string type = NodeValueTypeName(in.type);
        if (auto c = node.inputConnections.find(in.name); c != node.inputConnections.end() && !c->second.empty()) {
          const MaterialConnection& conn = c->second.front();
          const MaterialNode* up = net.nodes.count(conn.upstreamNode) ? &net.nodes.at(conn.upstreamNode) : nullptr;
          const NodeDefinition* upDef = up ? reg.Find(up->nodeTypeId) : nullptr;
          o << "    <input name=\"" << in.name.GetString() << "\" type=\"" << type << "\" nodename=\""
            << XmlEscape(MtlxName(id, conn.upstreamNode)) << "\"";
          if (upDef && upDef->outputs.size() > 1) o << " output=\"" << conn.upstreamOutputName.GetString() << "\"";
          o << " />\n";
          continue;
        }
        auto p = node.parameters.find(in.name);
        if (p == node.parameters.end()) continue;
        std::string value;
        std::string extra;
        if (in.name == NodeInputTokens().file) {
          if (auto* tex = ValueGet<PrimPath>(p->second)) {
            value = files.FileFor(*tex);
            const std::string cs = ValueGetOr(node.parameters.count(NodeInputTokens().colorspace)
                                                  ? node.parameters.at(NodeInputTokens().colorspace) : Value(), std::string("srgb_texture"));
            extra = " colorspace=\"" + cs + "\"";
          }
        } else if (in.type == NodeValueType::Integer && !in.allowedValues.empty() && in.name == NodeInputTokens().alpha_mode) {
          value = std::to_string(int(AsDouble(p->second, 0)));
        } else {
          value = MtlxValue(p->second);
        }
        if (value.empty() && in.type != NodeValueType::String && in.type != NodeValueType::Filename) continue;
        o << "    <input name=\"" << in.name.GetString() << "\" type=\"" << type << "\" value=\"" << XmlEscape(value) << "\"" << extra << " />\n";
      }
      o << "  </" << def->mtlxCategory << ">\n";
      if (def->context == Token("surface")) surfaceName = name;
    }
    if (!surfaceName.empty()) {
      o << "  <surfacematerial name=\"" << XmlEscape(id.GetName().GetString()) << "\" type=\"material\">\n"
        << "    <input name=\"surfaceshader\" type=\"surfaceshader\" nodename=\"" << XmlEscape(surfaceName) << "\" />\n"
        << "  </surfacematerial>\n";
    }
  }
  o << "</materialx>\n";
  return o.str();
}

// --- JSON dump ------------------------------------------------------------------------------

json ValueJson(const Value& v) {
  if (auto* s = ValueGet<std::string>(v)) return *s;
  if (auto* t = ValueGet<Token>(v)) return t->GetString();
  if (auto* p = ValueGet<PrimPath>(v)) return p->GetString();
  if (auto* b = ValueGet<bool>(v)) return *b;
  if (auto* i = ValueGet<int>(v)) return *i;
  if (auto* f = ValueGet<float>(v)) return *f;
  if (auto* d = ValueGet<double>(v)) return *d;
  if (auto* v2 = ValueGet<glm::vec2>(v)) return json{v2->x, v2->y};
  if (auto* v3 = ValueGet<glm::vec3>(v)) return json{v3->x, v3->y, v3->z};
  if (auto* v4 = ValueGet<glm::vec4>(v)) return json{v4->x, v4->y, v4->z, v4->w};
  return nullptr;
}

json NetworkJson(const MaterialNetwork& net) {
  json nodes = json::object();
  for (const auto& [path, node] : net.nodes) {
    json params = json::object(), conns = json::object();
    for (const auto& [k, v] : node.parameters) params[k.GetString()] = ValueJson(v);
    for (const auto& [k, cs] : node.inputConnections) {
      for (const auto& c : cs) conns[k.GetString()].push_back({{"node", c.upstreamNode.GetString()}, {"output", c.upstreamOutputName.GetString()}});
    }
    nodes[path.GetString()] = {{"type", node.nodeTypeId.GetString()}, {"parameters", params}, {"connections", conns}};
  }
  json terms = json::object();
  for (const auto& [k, c] : net.terminals) terms[k.GetString()] = {{"node", c.upstreamNode.GetString()}, {"output", c.upstreamOutputName.GetString()}};
  return {{"nodes", nodes}, {"terminals", terms}};
}

std::string WriteJson(SceneDelegate& scene, const RenderIndex& index) {
  const auto& t = PrimTypeTokens();
  const auto& pv = PrimvarTokens();
  json rprims = json::array();
  for (const PrimPath& id : index.GetRprimIds()) {
    const glm::dmat4 m = scene.GetTransform(id);
    json xf = json::array();
    for (int c = 0; c < 4; ++c) {
      for (int r = 0; r < 4; ++r) xf.push_back(m[c][r]);
    }
    json primvars = json::object();
    for (const PrimvarDescriptor& d : scene.GetPrimvarDescriptors(id, Interpolation::Vertex)) {
      const Value v = scene.Get(id, d.name);
      std::size_t n = 0;
      std::visit([&](const auto& a) {
        using A = std::decay_t<decltype(a)>;
        if constexpr (std::is_same_v<A, ValueArray<glm::vec2>> || std::is_same_v<A, ValueArray<glm::vec3>> ||
                      std::is_same_v<A, ValueArray<glm::vec4>> || std::is_same_v<A, ValueArray<float>> || std::is_same_v<A, ValueArray<int>>) {
          n = a.size();
        }
      }, v);
      primvars[d.name.GetString()] = {{"interpolation", InterpolationName(d.interpolation)}, {"role", PrimvarRoleName(d.role)}, {"count", n}};
    }
    const MeshTopology topo = scene.GetMeshTopology(id);
    const Range3d ext = scene.GetExtent(id);
    rprims.push_back({{"id", id.GetString()},
                      {"type", index.GetRprimType(id).GetString()},
                      {"transform", xf},
                      {"visible", scene.GetVisible(id)},
                      {"doubleSided", scene.GetDoubleSided(id)},
                      {"material", scene.GetMaterialId(id).GetString()},
                      {"faces", topo.faceVertexCounts.size()},
                      {"faceVertexIndices", topo.faceVertexIndices.size()},
                      {"points", ValueGetOr(scene.Get(id, pv.points), ValueArray<glm::vec3>()).size()},
                      {"extent", ext.IsEmpty() ? json(nullptr) : json{{ext.min.x, ext.min.y, ext.min.z}, {ext.max.x, ext.max.y, ext.max.z}}},
                      {"primvars", primvars}});
  }
  json materials = json::object();
  for (const PrimPath& id : index.GetSprimIds(t.material)) materials[id.GetString()] = NetworkJson(scene.GetMaterialResource(id));
  json textures = json::array();
  for (const PrimPath& id : index.GetBprimIds(t.texture)) {
    textures.push_back({{"id", id.GetString()},
                        {"colorSpace", ValueGetOr(scene.Get(id, TextureTokens().colorSpace), Token()).GetString()},
                        {"sourcePath", ValueGetOr(scene.Get(id, TextureTokens().sourcePath), std::string())}});
  }
  json cameras = json::array(), lights = json::array();
  const auto& ct = CameraTokens();
  for (const PrimPath& id : index.GetSprimIds(t.camera)) {
    json c = {{"id", id.GetString()}};
    for (const Token& k : {ct.projection, ct.yfov, ct.aspectRatio, ct.xmag, ct.ymag, ct.znear, ct.zfar, ct.sourceName}) {
      const json v = ValueJson(scene.GetCameraParamValue(id, k));
      if (!v.is_null()) c[k.GetString()] = v;
    }
    cameras.push_back(c);
  }
  const auto& lt = LightTokens();
  for (const PrimPath& id : index.GetSprimIds(t.light)) {
    json l = {{"id", id.GetString()}};
    for (const Token& k : {lt.lightType, lt.color, lt.intensity, lt.range, lt.innerConeAngle, lt.outerConeAngle}) {
      const json v = ValueJson(scene.GetLightParamValue(id, k));
      if (!v.is_null()) l[k.GetString()] = v;
    }
    lights.push_back(l);
  }
  return json{{"generator", "hdgltf convert"}, {"rprims", rprims}, {"materials", materials}, {"textures", textures},
              {"cameras", cameras}, {"lights", lights}}
             .dump(1) + "\n";
}

}  // namespace

Expected<ConversionReport> ConvertScene(SceneDelegate& scene, const RenderIndex& index, const std::string& output) {
  ConversionReport report;
  const fs::path out(output);
  const std::string ext = out.extension().string();
  if (ext != ".usda" && ext != ".mtlx" && ext != ".json") {
    return MakeError(ErrorCode::InvalidValue, "unknown output format '" + ext + "' (use .usda, .mtlx or .json)", output);
  }
  const std::string relDir = out.stem().string() + "_textures";
  TextureFiles files(scene, out.parent_path() / relDir, relDir, report);
  std::string text;
  if (ext == ".usda") text = UsdWriter(scene, index, files, report).Write();
  else if (ext == ".mtlx") text = WriteMtlx(scene, index, files, report);
  else text = WriteJson(scene, index);
  std::ofstream f(output, std::ios::binary | std::ios::trunc);
  f << text;
  if (!f) return MakeError(ErrorCode::ImageIO, "cannot write the output file", output);
  report.files.insert(report.files.begin(), output);
  // One warning per distinct message.
  std::sort(report.warnings.begin(), report.warnings.end());
  report.warnings.erase(std::unique(report.warnings.begin(), report.warnings.end()), report.warnings.end());
  return report;
}

namespace {
// Loads and converts one file; returns "" or a one-line error. Warnings are appended.
std::string ConvertOne(const std::string& input, const std::string& output, std::vector<std::string>& messages) {
  PluginRegistry& reg = PluginRegistry::GetInstance();
  auto type = reg.FindSceneDelegateForExtension(fs::path(input).extension().string());
  if (!type) {
    Error e = type.error();
    e.file = input;
    return e.ToString();
  }
  auto scene = reg.CreateSceneDelegate(type->typeName);
  if (!scene) return scene.error().ToString();
  SceneSource src;
  src.path = input;
  if (auto ok = (*scene)->Load(src, {}); !ok) return ok.error().ToString();
  RecordingRenderDelegate rd;
  RenderIndex index(rd);
  (*scene)->Populate(index);
  auto report = ConvertScene(**scene, index, output);
  for (const Diagnostic& d : (*scene)->GetDiagnostics()) messages.push_back(d.ToString());
  if (!report) return report.error().ToString();
  for (const std::string& w : report->warnings) messages.push_back("warning: " + w);
  messages.push_back("wrote " + output + " (" + std::to_string(report->files.size()) + " files, " +
                     std::to_string(report->warnings.size()) + " warnings)");
  return {};
}
bool KnownFormat(const std::string& ext) { return ext == ".usda" || ext == ".mtlx" || ext == ".json"; }
}  // namespace

int RunConvert(const std::string& input, const std::string& output) {
  const std::string ext = fs::path(output).extension().string();
  if (!KnownFormat(ext)) {
    std::cerr << "hdgltf: " << output << ": unknown output format '" << ext << "' (use .usda, .mtlx or .json)\n";
    return 2;
  }
  std::vector<std::string> messages;
  const std::string error = ConvertOne(input, output, messages);
  for (const std::string& m : messages) std::cerr << "hdgltf: " << m << "\n";
  if (!error.empty()) {
    std::cerr << "hdgltf: " << error << "\n";
    return 1;
  }
  return 0;
}

int RunConvertBatch(const std::vector<std::string>& inputs, const std::string& outDir, const std::string& format, int jobs) {
  if (!KnownFormat("." + format)) {
    std::cerr << "hdgltf: unknown format '" << format << "' (usda, mtlx, json)\n";
    return 2;
  }
  std::vector<std::string> missing;
  const std::vector<std::string> files = ExpandInputs(inputs, missing);
  std::error_code ec;
  fs::create_directories(outDir, ec);
  if (ec) {
    std::cerr << "hdgltf: " << outDir << ": " << ec.message() << "\n";
    return 1;
  }
  // Outputs named by stem; repeated stems get the input's index to stay distinct.
  std::vector<std::string> outputs(files.size());
  std::map<std::string, int> stems;
  for (std::size_t i = 0; i < files.size(); ++i) {
    std::string stem = fs::path(files[i]).stem().string();
    if (stems[stem]++) stem += "_" + std::to_string(i);
    outputs[i] = (fs::path(outDir) / (stem + "." + format)).string();
  }
  const std::vector<std::string> errors = RunBatch(files, jobs, false, [&](std::size_t k) {
    std::vector<std::string> messages;
    return ConvertOne(files[k], outputs[k], messages);
  });
  std::size_t failed = missing.size();
  for (const std::string& e : errors) failed += !e.empty();
  std::printf("%zu files, %zu converted, %zu failed\n", files.size() + missing.size(), files.size() + missing.size() - failed, failed);
  for (const std::string& e : errors) {
    if (!e.empty()) std::printf("  %s\n", e.c_str());
  }
  for (const std::string& m : missing) std::printf("  %s: no such file\n", m.c_str());
  return failed ? 1 : 0;
}

}  // namespace hdgltf::cli
