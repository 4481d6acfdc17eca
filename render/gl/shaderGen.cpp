#include "shaderGen.h"

#include <cmath>
#include <cstdio>
#include <map>
#include <mutex>
#include <set>
#include <sstream>

#include "hdgltf/schema/tokens.h"

namespace hdgltf::gl {
namespace {

const char* GlslType(NodeValueType t) {
  switch (t) {
    case NodeValueType::Boolean: return "bool";
    case NodeValueType::Integer: return "int";
    case NodeValueType::Float: return "float";
    case NodeValueType::Vector2: return "vec2";
    case NodeValueType::Vector3:
    case NodeValueType::Color3: return "vec3";
    case NodeValueType::Vector4:
    case NodeValueType::Color4: return "vec4";
    case NodeValueType::Matrix33: return "mat3";
    default: return nullptr;
  }
}

std::uint64_t Fnv1a(const std::string& s) {
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char c : s) {
    h ^= c;
    h *= 1099511628211ull;
  }
  return h;
}

std::string AsString(const Value& v) {
  if (auto* s = ValueGet<std::string>(v)) return *s;
  if (auto* t = ValueGet<Token>(v)) return t->GetString();
  if (auto* p = ValueGet<PrimPath>(v)) return p->GetString();
  return {};
}

int AsInt(const Value& v, int fallback) {
  if (auto* i = ValueGet<int>(v)) return *i;
  if (auto* f = ValueGet<float>(v)) return int(*f);
  if (auto* b = ValueGet<bool>(v)) return *b ? 1 : 0;
  return fallback;
}

SamplerState::Wrap ParseWrap(const std::string& s) {
  if (s == "clamp") return SamplerState::Wrap::Clamp;
  if (s == "mirror") return SamplerState::Wrap::Mirror;
  if (s == "constant") return SamplerState::Wrap::Constant;
  return SamplerState::Wrap::Periodic;
}


// The tangent frame (normal maps, KHR_materials_anisotropy). With TANGENT: the interpolated
// frame, bitangent = cross(N, T) * w (§3.7.2.1). Without it on triangles: a frame from
// screen-space derivatives of position and UV. Points and lines without TANGENT have none
// (no surface to derive a frame from). false: no frame here.
const char* kTangentFrameAttributeGlsl = R"GLSL(
bool hdTangentFrame(vec3 n, vec2 uv, out vec3 t, out vec3 b) {
  t = v_tangent.xyz - n * dot(n, v_tangent.xyz);
  b = v_bitangent - n * dot(n, v_bitangent);
  if (dot(t, t) <= 0.0 || dot(b, b) <= 0.0) return false;  // zero-length tangent / w = 0
  if (!gl_FrontFacing) { t = -t; b = -b; }
  t = normalize(t);
  b = normalize(b);
  return true;
}
)GLSL";
const char* kTangentFrameDerivativeGlsl = R"GLSL(
bool hdTangentFrame(vec3 n, vec2 uv, out vec3 t, out vec3 b) {
  vec3 dp1 = dFdx(v_position), dp2 = dFdy(v_position);
  vec2 duv1 = dFdx(uv), duv2 = dFdy(uv);
  float det = duv1.x * duv2.y - duv2.x * duv1.y;
  t = vec3(0.0); b = vec3(0.0);
  if (det == 0.0) return false;  // degenerate UVs: no frame
  t = (dp1 * duv2.y - dp2 * duv1.y) / det;
  vec3 bv = (dp2 * duv1.x - dp1 * duv2.x) / det;
  t = t - n * dot(n, t);
  if (dot(t, t) < 1e-24) return false;
  t = normalize(t);
  // The image's up is -dP/dv (glTF's v points down); mirrored UVs flip the bitangent.
  b = cross(n, t) * (dot(cross(n, t), bv) > 0.0 ? -1.0 : 1.0);
  return true;
}
)GLSL";
const char* kTangentFrameNoneGlsl = R"GLSL(
bool hdTangentFrame(vec3 n, vec2 uv, out vec3 t, out vec3 b) { t = vec3(0.0); b = vec3(0.0); return false; }
)GLSL";
const char* kNormalMapGlsl = R"GLSL(
vec3 hdNormalMap(vec3 n, vec2 uv, vec3 tn) {
  vec3 t, b;
  if (!hdTangentFrame(n, uv, t, b)) return n;
  return hdSafeNormalize(mat3(t, b, n) * tn, n);
}
)GLSL";
// KHR_materials_anisotropy: the direction at `rotation` radians from the tangent toward the
// bitangent (zero without a frame: the lobe stays isotropic).
const char* kAnisotropyGlsl = R"GLSL(
vec3 hdAnisotropyDirection(vec3 n, vec2 uv, float rotation) {
  vec3 t, b;
  if (!hdTangentFrame(n, uv, t, b)) return vec3(0.0);
  return t * cos(rotation) + b * sin(rotation);
}
)GLSL";
// MaterialX place2d in MaterialX's texture space (v up): pivot, scale (divides), rotate
// (degrees, counter-clockwise), offset (subtracted); operationorder 0 = SRT, 1 = TRS.
const char* kPlace2dGlsl = R"GLSL(
vec2 hdPlace2d(vec2 uv, vec2 pivot, vec2 scale, float rotateDeg, vec2 offset, int order) {
  vec2 m = vec2(uv.x, 1.0 - uv.y) - pivot;
  float a = radians(rotateDeg);
  mat2 rot = mat2(cos(a), sin(a), -sin(a), cos(a));
  if (order == 0) m = rot * (m / scale) - offset;
  else m = (rot * (m - offset)) / scale;
  m += pivot;
  return vec2(m.x, 1.0 - m.y);
}
)GLSL";

std::mutex& ModelMutex() {
  static std::mutex m;
  return m;
}
std::map<Token, SurfaceModel>& Models() {
  static std::map<Token, SurfaceModel> models;
  return models;
}
const SurfaceModel* FindModel(const Token& type) {
  std::lock_guard lock(ModelMutex());
  auto it = Models().find(type);
  return it == Models().end() ? nullptr : &it->second;  // entries are never erased
}

class Emitter {
 public:
  Emitter(const MaterialNetwork& net, const NodeRegistry& reg, const std::function<bool(const PrimPath&)>& avail,
          CompiledNetwork& out)
      : _net(net), _reg(reg), _avail(avail), _out(out) {}

  bool Run() {
    const auto& terms = MaterialTerminalTokens();
    auto t = _net.terminals.find(terms.surface);
    if (t == _net.terminals.end()) return Fail("network has no 'surface' terminal");
    const MaterialNode* surface = Node(t->second.upstreamNode);
    if (!surface) return Fail("surface terminal names a missing node");
    if (surface->nodeTypeId != NodeTypeTokens().gltf_pbr && !FindModel(surface->nodeTypeId)) {
      std::string supported;
      for (const Token& m : GetSurfaceModelTypes()) supported += (supported.empty() ? "" : ", ") + m.GetString();
      return Fail("node " + t->second.upstreamNode.GetString() + ": surface type '" + surface->nodeTypeId.GetString() +
                  "' is not executed by the GL backend (supported: " + supported + ")");
    }
    _out.surfaceType = surface->nodeTypeId;
    if (!Visit(t->second.upstreamNode)) return false;
    _out.libraries = (_usesPlace2d ? std::string(kPlace2dGlsl) : std::string()) + _modelGlsl;
    _out.signature = _sig.str();
    _out.structureHash = Fnv1a(_out.signature);
    _out.surfaceCode = _code.str();
    return true;
  }

 private:
  bool Fail(const std::string& msg) {
    _out.errors.push_back(msg);
    return false;
  }
  const MaterialNode* Node(const PrimPath& p) const {
    auto it = _net.nodes.find(p);
    return it == _net.nodes.end() ? nullptr : &it->second;
  }
  const Value* Param(const MaterialNode& n, const Token& input) const {
    auto it = n.parameters.find(input);
    return it == n.parameters.end() ? nullptr : &it->second;
  }
  // Structural parameter value (part of the signature), falling back to the definition's default.
  Value Structural(int k, const MaterialNode& n, const NodeDefinition& def, const Token& input) {
    const Value* v = Param(n, input);
    Value value = v ? *v : Value();
    if (!v) {
      if (const NodeInputDef* in = def.FindInput(input)) value = in->defaultValue;
    }
    std::string text = AsString(value);
    if (text.empty()) text = std::to_string(AsInt(value, 0));
    _sig << " " << k << "." << input.GetString() << "=" << text;
    return value;
  }

  // GLSL expression for an input: upstream variable, or a uniform holding the value.
  // Empty when the input is unconnected and has no value (the node then uses a builtin).
  std::string In(int k, const MaterialNode& n, const NodeDefinition& def, const Token& input) {
    if (auto c = n.inputConnections.find(input); c != n.inputConnections.end() && !c->second.empty()) {
      const MaterialConnection& conn = c->second.front();
      auto idx = _index.find(conn.upstreamNode);
      if (idx == _index.end()) return {};
      _sig << " " << k << "." << input.GetString() << "<-" << idx->second << "." << conn.upstreamOutputName.GetString();
      return "n" + std::to_string(idx->second) + "_" + conn.upstreamOutputName.GetString();
    }
    const NodeInputDef* in = def.FindInput(input);
    if (!in) return {};
    const Value* v = Param(n, input);
    const Value value = v ? *v : in->defaultValue;
    if (ValueIsEmpty(value) || !GlslType(in->type)) return {};
    Value stored = value;
    if (in->type == NodeValueType::Float) {  // ints/doubles are valid float parameters
      if (auto* d = ValueGet<double>(value)) stored = float(*d);
      if (auto* i = ValueGet<int>(value)) stored = float(*i);
    }
    const std::string name = "u" + std::to_string(k) + "_" + input.GetString();
    _sig << " " << k << "." << input.GetString() << "=u";
    _out.uniforms.push_back({name, in->type, stored, _pathOf[k], input});
    _decls << "uniform " << GlslType(in->type) << " " << name << ";\n";
    return name;
  }

  bool Visit(const PrimPath& path) {
    if (_index.count(path)) return true;
    if (_visiting.count(path)) return Fail("node " + path.GetString() + " is part of a cycle");
    const MaterialNode* n = Node(path);
    if (!n) return Fail("connection to missing node " + path.GetString());
    const NodeDefinition* def = _reg.Find(n->nodeTypeId);
    if (!def) return Fail("node " + path.GetString() + ": unknown node type '" + n->nodeTypeId.GetString() + "'");
    _visiting.insert(path);
    for (const auto& [input, conns] : n->inputConnections) {
      for (const auto& c : conns) {
        if (!Visit(c.upstreamNode)) return false;
      }
    }
    _visiting.erase(path);
    const int k = int(_pathOf.size());
    _index[path] = k;
    _pathOf.push_back(path);
    _sig << "|" << k << ":" << n->nodeTypeId.GetString();
    return EmitNode(k, *n, *def);
  }

  // A texture lookup for node k; returns the vec4 expression, or empty if the texture is absent.
  std::string Sample(int k, const MaterialNode& n, const NodeDefinition& def) {
    const auto& in = NodeInputTokens();
    const Value file = Structural(k, n, def, in.file);
    PrimPath tex;
    if (auto* p = ValueGet<PrimPath>(file)) tex = *p;
    else if (auto* s = ValueGet<std::string>(file); s && !s->empty()) {
      if (auto parsed = PrimPath::Parse(*s)) tex = *parsed;
    }
    const bool present = !tex.IsEmpty() && _avail(tex);
    _sig << " " << k << ".present=" << present;
    if (!present) return {};
    const int set = AsInt(Structural(k, n, def, in.uvindex), 0);
    SamplerState sampler;
    sampler.wrapS = ParseWrap(AsString(Structural(k, n, def, in.uaddressmode)));
    sampler.wrapT = ParseWrap(AsString(Structural(k, n, def, in.vaddressmode)));
    sampler.nearest = AsString(Structural(k, n, def, in.filtertype)) == "closest";
    if (def.FindInput(in.minfilter)) sampler.minNearest = AsString(Structural(k, n, def, in.minfilter)) == "closest";
    if (def.FindInput(in.mipfilter)) {
      const std::string mip = AsString(Structural(k, n, def, in.mipfilter));
      sampler.mip = mip == "none" ? SamplerState::Mip::None : mip == "closest" ? SamplerState::Mip::Nearest : SamplerState::Mip::Linear;
    }
    std::string uv = In(k, n, def, in.texcoord);
    int uvSet = -1;
    double uvAreaScale = 1.0, uvMinScale = 1.0;
    if (uv.empty()) {
      uvSet = set;
      if (set < 0 || set > 3) {
        _out.errors.push_back("node " + _pathOf[k].GetString() + ": uvindex " + std::to_string(set) + " is outside 0..3");
        return {};
      }
      uv = "HD_ST" + std::to_string(set);
      _out.texcoordSetsRead |= 1u << set;
    }
    // Texture placement (MaterialX place2d; KHR_texture_transform maps onto it): emitted only
    // when the node sets or connects a placement input, so plain textures pay nothing.
    bool placed = false;
    for (const Token& t : {in.scale, in.rotate, in.offset, in.pivot}) {
      if (n.parameters.count(t) || n.inputConnections.count(t)) placed = true;
    }
    _sig << " " << k << ".placed=" << placed;
    if (placed) {
      _usesPlace2d = true;
      // The finest sampled mip level follows the coordinate's scale (docs/rendering.md).
      if (n.inputConnections.count(in.scale)) {
        uvSet = -1;
      } else if (auto it = n.parameters.find(in.scale); it != n.parameters.end()) {
        if (auto* v = ValueGet<glm::vec2>(it->second)) {
          uvAreaScale = std::abs(double(v->x) * double(v->y));
          uvMinScale = std::min(std::abs(double(v->x)), std::abs(double(v->y)));
        } else {
          uvSet = -1;
        }
      }
      const std::string placedUv = "n" + std::to_string(k) + "_uv";
      _code << "  vec2 " << placedUv << " = hdPlace2d(" << uv << ", " << In(k, n, def, in.pivot) << ", " << In(k, n, def, in.scale)
            << ", " << In(k, n, def, in.rotate) << ", " << In(k, n, def, in.offset) << ", "
            << AsInt(Structural(k, n, def, in.operationorder), 1) << ");\n";
      uv = placedUv;
    }
    const std::string sampler2d = "t" + std::to_string(k);
    _out.textures.push_back({sampler2d, tex, sampler, uvSet, uvAreaScale, uvMinScale});
    _decls << "uniform sampler2D " << sampler2d << ";\n";
    _lastUv = uv;
    // Color textures arrive in linear Rec.709 (hardware sRGB decode or CPU conversion) and
    // move to the working space here; raw data (normals, metallic-roughness, occlusion) never does.
    const bool isColor = AsString(Structural(k, n, def, in.colorspace)) != "raw";
    const std::string lookup = "texture(" + sampler2d + ", " + uv + ")";
    return isColor ? "hdToWorking(" + lookup + ")" : lookup;
  }

  // Channels of image node k's lookup that the network reads: one for a float image; for a
  // vector3/color3 image whose every consumer is an extract_vector3, just the extracted
  // components (glTF metallic-roughness reads G and B); otherwise RGB, or RGBA for color4.
  std::uint8_t ChannelsRead(int k, const Token& type, int channel) const {
    const auto& types = NodeTypeTokens();
    if (type == types.gltf_image_float) return std::uint8_t(1u << (channel >= 1 && channel <= 3 ? channel : 0));
    if (type == types.gltf_image_color4) return 0xF;
    std::uint8_t mask = 0;
    for (const auto& [path, node] : _net.nodes) {
      for (const auto& [input, connections] : node.inputConnections) {
        for (const MaterialConnection& c : connections) {
          if (c.upstreamNode != _pathOf[k]) continue;
          if (node.nodeTypeId != types.extract_vector3) return 0x7;
          auto it = node.parameters.find(NodeInputTokens().index);
          const int index = it == node.parameters.end() ? -1 : AsInt(it->second, -1);
          if (index < 0 || index > 2) return 0x7;  // unset or unreadable: assume all three
          mask |= std::uint8_t(1u << index);
        }
      }
    }
    return mask ? mask : 0x7;
  }

  bool EmitNode(int k, const MaterialNode& n, const NodeDefinition& def) {
    const auto& types = NodeTypeTokens();
    const auto& in = NodeInputTokens();
    const std::string K = "n" + std::to_string(k) + "_";
    std::ostringstream& c = _code;
    const Token& type = n.nodeTypeId;
    if (type == types.texcoord_vector2) {
      const int set = AsInt(Structural(k, n, def, in.index), 0);
      if (set < 0 || set > 3) return Fail("node " + _pathOf[k].GetString() + ": texcoord index outside 0..3");
      _out.texcoordSetsRead |= 1u << set;
      c << "  vec2 " << K << "out = HD_ST" << set << ";\n";
    } else if (type == types.geomcolor_color4) {
      Structural(k, n, def, in.index);
      _out.readsVertexColor = true;
      c << "  vec4 " << K << "out = HD_COLOR0;\n";
    } else if (type == types.gltf_colorimage) {
      const std::string tex = Sample(k, n, def);
      const std::string color = In(k, n, def, in.color);
      std::string geom = In(k, n, def, in.geomcolor);
      const std::string fallback = In(k, n, def, in.default_);
      c << "  vec4 " << K << "t = " << (tex.empty() ? fallback : tex) << ";\n";
      c << "  vec4 " << K << "m = " << K << "t * " << color << " * " << (geom.empty() ? "vec4(1.0)" : geom) << ";\n";
      c << "  vec3 " << K << "outcolor = " << K << "m.rgb;\n";
      c << "  float " << K << "outa = " << K << "m.a;\n";
    } else if (type == types.gltf_image_float || type == types.gltf_image_color3 || type == types.gltf_image_color4 ||
               type == types.gltf_image_vector3) {
      const std::string tex = Sample(k, n, def);
      const std::string fallback = In(k, n, def, in.default_);
      const bool hasFactor = def.FindInput(in.factor) != nullptr;
      const std::string factor = hasFactor ? In(k, n, def, in.factor) : std::string();
      std::string swz;
      const char* glslOut = "float";
      int ch = -1;
      if (type == types.gltf_image_float) {
        ch = AsInt(Structural(k, n, def, in.channel), -1);
        swz = ch == 1 ? ".g" : ch == 2 ? ".b" : ch == 3 ? ".a" : ".r";
      } else if (type == types.gltf_image_color4) {
        swz = "";
        glslOut = "vec4";
      } else {
        swz = ".rgb";
        glslOut = "vec3";
      }
      if (!tex.empty()) _out.textures.back().channels = ChannelsRead(k, type, ch);
      c << "  " << glslOut << " " << K << "out = " << (tex.empty() ? fallback : "(" + tex + ")" + swz);
      if (!factor.empty()) c << " * " << factor;
      c << ";\n";
    } else if (type == types.gltf_normalmap) {
      const std::string tex = Sample(k, n, def);
      if (tex.empty()) {
        c << "  vec3 " << K << "out = HD_NG;\n";  // no map: the geometric normal
      } else {
        _out.usesNormalMap = true;
        _out.textures.back().channels = 0x7;  // xyz
        const std::string scale = In(k, n, def, in.normal_scale);
        c << "  vec3 " << K << "tn = (" << tex << ").rgb * 2.0 - 1.0;\n";
        c << "  " << K << "tn.xy *= " << scale << ";\n";
        c << "  vec3 " << K << "out = hdNormalMap(HD_NG, " << _lastUv << ", " << K << "tn);\n";
      }
    } else if (type == types.extract_vector3) {
      const int index = AsInt(Structural(k, n, def, in.index), 0);
      if (index < 0 || index > 2) return Fail("node " + _pathOf[k].GetString() + ": extract index outside 0..2");
      c << "  float " << K << "out = (" << In(k, n, def, in.in) << ")[" << index << "];\n";
    } else if (type == types.extract_color3) {
      const int index = AsInt(Structural(k, n, def, in.index), 0);
      if (index < 0 || index > 2) return Fail("node " + _pathOf[k].GetString() + ": extract index outside 0..2");
      c << "  float " << K << "out = (" << In(k, n, def, in.in) << ")[" << index << "];\n";
    } else if (type == types.multiply_color3FA) {
      c << "  vec3 " << K << "out = " << In(k, n, def, in.in1) << " * " << In(k, n, def, in.in2) << ";\n";
    } else if (type == types.subtract_float) {
      c << "  float " << K << "out = " << In(k, n, def, in.in1) << " - " << In(k, n, def, in.in2) << ";\n";
    } else if (type == types.add_float) {
      c << "  float " << K << "out = " << In(k, n, def, in.in1) << " + " << In(k, n, def, in.in2) << ";\n";
    } else if (type == types.atan2_float) {
      // GLSL leaves atan(0, 0) undefined; MaterialX and C give 0.
      const std::string y = In(k, n, def, in.iny), x = In(k, n, def, in.inx);
      c << "  float " << K << "y = " << y << ", " << K << "x = " << x << ";\n";
      c << "  float " << K << "out = (" << K << "x == 0.0 && " << K << "y == 0.0) ? 0.0 : atan(" << K << "y, " << K << "x);\n";
    } else if (type == types.max_float) {
      c << "  float " << K << "out = max(" << In(k, n, def, in.in1) << ", " << In(k, n, def, in.in2) << ");\n";
    } else if (type == types.multiply_float) {
      c << "  float " << K << "out = " << In(k, n, def, in.in1) << " * " << In(k, n, def, in.in2) << ";\n";
    } else if (type == types.multiply_color3) {
      c << "  vec3 " << K << "out = " << In(k, n, def, in.in1) << " * " << In(k, n, def, in.in2) << ";\n";
    } else if (type == types.mix_float) {
      c << "  float " << K << "out = mix(" << In(k, n, def, in.bg) << ", " << In(k, n, def, in.fg) << ", "
        << In(k, n, def, in.mix) << ");\n";
    } else if (type == types.gltf_pbr) {
      _out.alphaMode = AsInt(Structural(k, n, def, in.alpha_mode), 0);
      _out.unlit = AsInt(Structural(k, n, def, in.unlit), 0) != 0;
      _out.usesColor0 = true;  // glTF: COLOR_0 always multiplies base color
      const std::string normal = In(k, n, def, in.normal);
      const std::string coatNormal = In(k, n, def, in.clearcoat_normal);
      c << "  s.baseColor = " << In(k, n, def, in.base_color) << ";\n";
      c << "  s.alpha = " << In(k, n, def, in.alpha) << ";\n";
      c << "  s.metallic = " << In(k, n, def, in.metallic) << ";\n";
      c << "  s.roughness = " << In(k, n, def, in.roughness) << ";\n";
      c << "  s.normal = " << (normal.empty() ? "HD_NG" : "hdSafeNormalize(" + normal + ", HD_NG)") << ";\n";
      c << "  s.occlusion = " << In(k, n, def, in.occlusion) << ";\n";
      c << "  s.emissive = " << In(k, n, def, in.emissive) << " * " << In(k, n, def, in.emissive_strength) << ";\n";
      c << "  s.alphaCutoff = " << In(k, n, def, in.alpha_cutoff) << ";\n";
      c << "  s.ior = " << In(k, n, def, in.ior) << ";\n";
      c << "  s.specular = " << In(k, n, def, in.specular) << ";\n";
      c << "  s.specularColor = " << In(k, n, def, in.specular_color) << ";\n";
      // The clearcoat layer costs nothing unless the material has one (structural).
      const bool coat = n.inputConnections.count(in.clearcoat) ||
                        (Param(n, in.clearcoat) && ValueGetOr(*Param(n, in.clearcoat), 0.0f) != 0.0f);
      _sig << " " << k << ".coat=" << coat;
      if (coat) {
        c << "  s.clearcoat = " << In(k, n, def, in.clearcoat) << ";\n";
        c << "  s.clearcoatRoughness = " << In(k, n, def, in.clearcoat_roughness) << ";\n";
        c << "  s.clearcoatNormal = " << (coatNormal.empty() ? "HD_NG" : "hdSafeNormalize(" + coatNormal + ", HD_NG)") << ";\n";
      }
      // So does the sheen layer (KHR_materials_sheen): a sheen color of zero disables it.
      const Value* sheenColor = Param(n, in.sheen_color);
      const bool sheen = n.inputConnections.count(in.sheen_color) ||
                         (sheenColor && ValueGetOr(*sheenColor, glm::vec3(0.0f)) != glm::vec3(0.0f));
      _sig << " " << k << ".sheen=" << sheen;
      if (sheen) {
        _out.usesSheen = true;
        c << "  s.sheenColor = " << In(k, n, def, in.sheen_color) << ";\n";
        c << "  s.sheenRoughness = " << In(k, n, def, in.sheen_roughness) << ";\n";
      }
      // And the thin film (KHR_materials_iridescence): a strength of zero disables it.
      const Value* iridescence = Param(n, in.iridescence);
      const bool film = n.inputConnections.count(in.iridescence) ||
                        (iridescence && ValueGetOr(*iridescence, 0.0f) != 0.0f);
      _sig << " " << k << ".iridescence=" << film;
      if (film) {
        _out.usesIridescence = true;
        c << "  s.iridescence = " << In(k, n, def, in.iridescence) << ";\n";
        c << "  s.iridescenceIor = " << In(k, n, def, in.iridescence_ior) << ";\n";
        c << "  s.iridescenceThickness = " << In(k, n, def, in.iridescence_thickness) << ";\n";
      }
      // And the anisotropic lobe (KHR_materials_anisotropy): a strength of zero disables it. Its
      // direction needs the tangent frame (TANGENT, or derivatives of TEXCOORD_0).
      const Value* anisotropy = Param(n, in.anisotropy_strength);
      const bool anisotropic = n.inputConnections.count(in.anisotropy_strength) ||
                               (anisotropy && ValueGetOr(*anisotropy, 0.0f) != 0.0f);
      _sig << " " << k << ".anisotropy=" << anisotropic;
      if (anisotropic) {
        _out.usesAnisotropy = true;
        _out.texcoordSetsRead |= 1u;
        c << "  s.anisotropy = " << In(k, n, def, in.anisotropy_strength) << ";\n";
        c << "  s.anisotropyDirection = hdAnisotropyDirection(s.normal, HD_ST0, " << In(k, n, def, in.anisotropy_rotation) << ");\n";
      }
      // And transmission (KHR_materials_transmission, with _volume and _dispersion): a
      // transmission of zero disables it, and with it the pass that captures the scene behind.
      const Value* transmission = Param(n, in.transmission);
      const bool transmissive = n.inputConnections.count(in.transmission) ||
                                (transmission && ValueGetOr(*transmission, 0.0f) != 0.0f);
      _sig << " " << k << ".transmission=" << transmissive;
      if (transmissive) {
        _out.usesTransmission = true;
        const Value* thickness = Param(n, in.thickness);
        _out.usesVolume = _out.usesVolume || n.inputConnections.count(in.thickness) || (thickness && ValueGetOr(*thickness, 0.0f) > 0.0f);
        c << "  s.transmission = " << In(k, n, def, in.transmission) << ";\n";
        c << "  s.thickness = " << In(k, n, def, in.thickness) << ";\n";
        c << "  s.attenuationColor = " << In(k, n, def, in.attenuation_color) << ";\n";
        c << "  s.attenuationDistance = " << In(k, n, def, in.attenuation_distance) << ";\n";
        c << "  s.dispersion = " << In(k, n, def, in.dispersion) << ";\n";
      }
    } else if (const SurfaceModel* model = FindModel(type)) {
      _out.alphaMode = model->alphaModeInput.IsEmpty() ? 0 : AsInt(Structural(k, n, def, model->alphaModeInput), 0);
      if (!model->alphaCutoffInput.IsEmpty()) {
        c << "  s.alphaCutoff = " << In(k, n, def, model->alphaCutoffInput) << ";\n";
      }
      std::string args;
      for (const NodeInputDef& input : def.inputs) {
        if (!GlslType(input.type)) {
          Structural(k, n, def, input.name);
          continue;
        }
        std::string e = In(k, n, def, input.name);
        if (e.empty()) e = std::string(GlslType(input.type)) + "(0)";
        args += ", " + e;
      }
      c << "  " << model->function << "(s" << args << ");\n";
      _modelGlsl += model->glsl + "\n";
    } else {
      return Fail("node " + _pathOf[k].GetString() + ": type '" + type.GetString() + "' is not executed by the GL backend");
    }
    return true;
  }

 public:
  std::string Declarations() const { return _decls.str(); }

 private:
  const MaterialNetwork& _net;
  const NodeRegistry& _reg;
  const std::function<bool(const PrimPath&)>& _avail;
  CompiledNetwork& _out;
  std::map<PrimPath, int> _index;
  std::set<PrimPath> _visiting;
  std::vector<PrimPath> _pathOf;
  std::ostringstream _sig, _code, _decls;
  std::string _lastUv;
  bool _usesPlace2d = false;
  std::string _modelGlsl;
};


}  // namespace


std::uint32_t PrimFeatures::Bits() const {
  return (hasNormals ? 1u : 0u) | (hasColor0 ? 2u : 0u) | (doubleSided ? 4u : 0u) | ((texcoordSets & 0xFu) << 4) |
         (hasTangents ? 1u << 8 : 0u) | (std::uint32_t(kind) << 9) | (reference ? 1u << 12 : 0u) |
         (perSample ? 1u << 13 : 0u);
}

PrimFeatures EffectiveFeatures(const CompiledNetwork& net, const PrimFeatures& prim) {
  PrimFeatures f;
  f.kind = prim.kind;
  f.hasNormals = prim.hasNormals;
  // glTF §3.7.2.1: without NORMAL, flat normals are used and TANGENT is ignored.
  f.hasTangents = prim.hasTangents && prim.hasNormals && (net.usesNormalMap || net.usesAnisotropy);
  f.texcoordSets = UsedTexcoordSets(net, prim);
  f.hasColor0 = prim.hasColor0 && net.usesColor0;
  f.doubleSided = prim.kind == PrimitiveKind::Triangles && prim.doubleSided;
  f.reference = prim.reference;
  f.perSample = prim.perSample && !prim.reference;
  return f;
}

ProgramKey MakeProgramKey(const CompiledNetwork& net, const PrimFeatures& prim) {
  return {net.structureHash, EffectiveFeatures(net, prim).Bits()};
}

std::string DescribeProgramKey(const CompiledNetwork& net, const PrimFeatures& prim) {
  const PrimFeatures f = EffectiveFeatures(net, prim);
  char hash[20];
  std::snprintf(hash, sizeof hash, "%08llx", static_cast<unsigned long long>(net.structureHash & 0xffffffffull));
  std::string d = net.surfaceType.GetString() + "#" + hash;
  d += f.kind == PrimitiveKind::Triangles ? " tri" : f.kind == PrimitiveKind::Lines ? " lines" : " points";
  for (int s = 0; s < 4; ++s) {
    if (f.texcoordSets & (1u << s)) d += " uv" + std::to_string(s);
  }
  if (!net.textures.empty()) d += " textures:" + std::to_string(net.textures.size());
  if (f.hasNormals) d += " normals";
  if (f.hasTangents) d += " tangents";
  else if (net.usesNormalMap || net.usesAnisotropy) d += f.kind == PrimitiveKind::Triangles ? " derivativeFrame" : " noTangentFrame";
  if (f.hasColor0) d += " color0";
  if (f.doubleSided) d += " doubleSided";
  if (f.reference) d += " reference";
  if (f.perSample) d += " perSample";
  d += net.alphaMode == 1 ? " mask" : net.alphaMode == 2 ? " blend" : " opaque";
  if (net.unlit || (f.kind != PrimitiveKind::Triangles && !f.hasNormals)) d += " unlit";
  return d;
}

void RegisterSurfaceModel(SurfaceModel model) {
  std::lock_guard lock(ModelMutex());
  Models()[model.nodeType] = std::move(model);
}

std::vector<Token> GetSurfaceModelTypes() {
  std::vector<Token> out = {NodeTypeTokens().gltf_pbr};
  std::lock_guard lock(ModelMutex());
  for (const auto& [t, m] : Models()) out.push_back(t);
  return out;
}

CompiledNetwork CompileNetwork(const MaterialNetwork& net, const NodeRegistry& registry,
                               const std::function<bool(const PrimPath&)>& textureAvailable) {
  CompiledNetwork out;
  out.errors = [&] {
    std::vector<std::string> msgs;
    for (const Error& e : registry.Validate(net)) msgs.push_back(e.message);
    return msgs;
  }();
  if (!out.errors.empty()) return out;
  Emitter e(net, registry, textureAvailable, out);
  if (!e.Run()) return out;
  if (!out.errors.empty()) return out;
  out.surfaceCode = e.Declarations() + "\x1f" + out.surfaceCode;  // split in GenerateShaders
  out.valid = true;
  return out;
}

std::uint32_t UsedTexcoordSets(const CompiledNetwork& net, const PrimFeatures& prim) {
  return net.texcoordSetsRead & prim.texcoordSets;
}

namespace {
// The vertex stage's position, the same declarations and statements in GenerateShaders and
// GenerateDepthShaders, gl_Position invariant in both: the two programs rasterize the same
// depths (GLSL 4.10 section 4.6.1), which the depth pre-pass's GL_LEQUAL test relies on.
// Per instance (an instanced batch's buffer, or constant attributes for a single draw): the
// model matrix relative to the instance's cell origin, and the prim id and cell; the cell's
// camera-relative offset (u_cellOffsets, per frame) moves it to camera-relative world (see
// glBatches.h). The statements leave `model` and `p` (camera-relative world) for the rest.
std::string PositionDeclarations() {
  return "layout(location = 0) in vec3 a_position;\n"
         "layout(location = 8) in mat4 a_instanceModel;\n"
         "layout(location = 15) in ivec2 a_instanceIds;  // prim id, cell\n"
         "uniform sampler2D u_cellOffsets;\n"
         "uniform mat4 u_viewRotationProjection;\n"
         "invariant gl_Position;\n";
}
std::string PositionStatements() {
  return "  mat4 model = a_instanceModel;  // object -> camera-relative world\n"
         "  const int cellWidth = " + std::to_string(kCellTextureWidth) + ";\n"
         "  model[3].xyz += texelFetch(u_cellOffsets, ivec2(a_instanceIds.y % cellWidth, a_instanceIds.y / cellWidth), 0).xyz;\n"
         "  vec4 p = model * vec4(a_position, 1.0);\n"
         "  gl_Position = u_viewRotationProjection * p;\n";
}
}  // namespace

ShaderSources GenerateShaders(const CompiledNetwork& net, const PrimFeatures& primIn) {
  const PrimFeatures prim = EffectiveFeatures(net, primIn);
  const std::uint32_t sets = prim.texcoordSets;
  const bool color0 = prim.hasColor0;
  const bool tangents = prim.hasTangents;
  const bool triangles = prim.kind == PrimitiveKind::Triangles;
  // Points and lines without NORMAL are drawn unlit, in their color (glTF §3.7.2.1).
  const bool unlit = net.unlit || (!triangles && !prim.hasNormals);
  std::ostringstream vs, fs;
  vs << "#version 410 core\n" << PositionDeclarations()
     << (prim.hasNormals ? "layout(location = 1) in vec3 a_normal;\n" : "")
     << (color0 ? "layout(location = 2) in vec4 a_color0;\n" : "")
     << (tangents ? "layout(location = 7) in vec4 a_tangent;\n" : "");
  for (int s = 0; s < 4; ++s) {
    if (sets & (1u << s)) vs << "layout(location = " << 3 + s << ") in vec2 a_st" << s << ";\n";
  }
  // Per instance, besides PositionDeclarations': the normal matrix.
  vs << "layout(location = 12) in vec3 a_instanceNormal0;\n"
     << "layout(location = 13) in vec3 a_instanceNormal1;\n"
     << "layout(location = 14) in vec3 a_instanceNormal2;\n"
     << "uniform mat3 u_toWorking;  // linear Rec.709 -> working space (COLOR_0 is linear Rec.709)\n"
     << "flat out int v_primId;\n"
     << "out vec3 v_position;\n"
     << (prim.hasNormals ? "out vec3 v_normal;\n" : "") << (color0 ? "out vec4 v_color0;\n" : "")
     << (tangents ? "out vec3 v_tangent;\nout vec3 v_bitangent;\n" : "")
     << (net.usesTransmission ? "flat out vec3 v_modelScale;\n" : "");
  for (int s = 0; s < 4; ++s) {
    if (sets & (1u << s)) vs << "out vec2 v_st" << s << ";\n";
  }
  vs << "void main() {\n" << PositionStatements()
     << "  v_position = p.xyz;\n"
     << "  v_primId = a_instanceIds.x;\n"
     << (prim.hasNormals ? "  v_normal = mat3(a_instanceNormal0, a_instanceNormal1, a_instanceNormal2) * a_normal;\n" : "")
     << (color0 ? "  v_color0 = vec4(u_toWorking * a_color0.rgb, a_color0.a);\n" : "")
     << (net.usesTransmission ? "  v_modelScale = vec3(length(model[0].xyz), length(model[1].xyz), length(model[2].xyz));\n" : "");
  if (tangents) {
    // Tangent and bitangent are directions on the surface: transformed by the model matrix
    // (the bitangent built in object space, so mirrored transforms keep the frame right).
    vs << "  v_tangent = mat3(model) * a_tangent.xyz;\n"
       << "  v_bitangent = mat3(model) * (cross(a_normal, a_tangent.xyz) * a_tangent.w);\n";
  }
  for (int s = 0; s < 4; ++s) {
    if (sets & (1u << s)) vs << "  v_st" << s << " = a_st" << s << ";\n";
  }
  vs << "}\n";

  const std::size_t split = net.surfaceCode.find('\x1f');
  const std::string decls = split == std::string::npos ? std::string() : net.surfaceCode.substr(0, split);
  const std::string body = split == std::string::npos ? net.surfaceCode : net.surfaceCode.substr(split + 1);
  fs << "#version 410 core\n#define HD_MAX_LIGHTS " << kMaxLights << "\n" << (prim.reference ? "#define HD_REFERENCE\n" : "")
     << (prim.perSample && !prim.reference ? "#define HD_PER_SAMPLE\n" : "")
     << (net.usesSheen ? "#define HD_SHEEN\n" : "")
     << (net.usesIridescence ? "#define HD_IRIDESCENCE\n" : "")
     << (net.usesAnisotropy ? "#define HD_ANISOTROPY\n" : "")
     << (net.usesTransmission ? "#define HD_TRANSMISSION\nflat in vec3 v_modelScale;\n" : "")
     << "in vec3 v_position;\n"
     << (prim.hasNormals ? "in vec3 v_normal;\n" : "") << (color0 ? "in vec4 v_color0;\n" : "")
     << (tangents ? "in vec3 v_tangent;\nin vec3 v_bitangent;\n" : "");
  for (int s = 0; s < 4; ++s) {
    if (sets & (1u << s)) fs << "in vec2 v_st" << s << ";\n#define HD_ST" << s << " v_st" << s << "\n";
    else fs << "#define HD_ST" << s << " vec2(0.0)\n";
  }
  fs << "#define HD_COLOR0 " << (color0 ? "v_color0" : "vec4(1.0)") << "\n"
     << "layout(location = 0) out vec4 o_color;\n"
     << "layout(location = 1) out vec4 o_normal;\n"
     << "layout(location = 2) out int o_primId;\n"
     << "flat in int v_primId;\n"
     << LightingGlsl()
     << (!(net.usesNormalMap || net.usesAnisotropy) ? ""
         : tangents  ? kTangentFrameAttributeGlsl
         : triangles ? kTangentFrameDerivativeGlsl
                     : kTangentFrameNoneGlsl)
     << (net.usesNormalMap ? kNormalMapGlsl : "") << (net.usesAnisotropy ? kAnisotropyGlsl : "")
     << net.libraries << decls << "void main() {\n";
  // Geometric normal: interpolated, or flat from derivatives when NORMAL is absent (§3.7.2.1);
  // back faces of double-sided materials flip it (§3.9.6).
  if (prim.hasNormals) fs << "  vec3 hdNg = hdSafeNormalize(v_normal, vec3(0.0, 0.0, 1.0));\n";
  else if (triangles) fs << "  vec3 hdNg = hdSafeNormalize(cross(dFdx(v_position), dFdy(v_position)), vec3(0.0, 0.0, 1.0));\n";
  else fs << "  vec3 hdNg = hdSafeNormalize(-v_position, vec3(0.0, 0.0, 1.0));\n";
  if (prim.doubleSided) fs << "  if (!gl_FrontFacing) hdNg = -hdNg;\n";
  fs << "#define HD_NG hdNg\n"
     << "  SurfaceInputs s = hdDefaultSurface(hdNg);\n"
     << body;
  if (color0) fs << "  s.baseColor *= v_color0.rgb;\n  s.alpha *= v_color0.a;\n";
  if (net.alphaMode == 1) fs << "  if (s.alpha < s.alphaCutoff) discard;\n  s.alpha = 1.0;\n";
  else if (net.alphaMode == 0) fs << "  s.alpha = 1.0;\n";
  if (unlit) fs << "  vec3 c = s.baseColor;\n";
  else fs << "  vec3 c = s.customColor ? s.color : s.unlit ? s.baseColor : hdShade(s, v_position);\n";
  if (net.alphaMode == 2) fs << "  o_color = vec4(c * s.alpha, s.alpha);  // premultiplied\n";
  else fs << "  o_color = vec4(c, 1.0);\n";
  fs << "  o_normal = vec4(s.normal, 1.0);\n  o_primId = v_primId;\n}\n";
  return {vs.str(), fs.str()};
}

ShaderSources GenerateDepthShaders() {
  return {std::string("#version 410 core\n") + PositionDeclarations() + "void main() {\n" + PositionStatements() + "}\n",
          "#version 410 core\nvoid main() {}\n"};
}

}  // namespace hdgltf::gl
