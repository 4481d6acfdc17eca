#include "shaderGen.h"

#include <map>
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
    if (surface->nodeTypeId != NodeTypeTokens().gltf_pbr) {
      return Fail("node " + t->second.upstreamNode.GetString() + ": surface type '" + surface->nodeTypeId.GetString() +
                  "' is not executed by the GL backend (supported: gltf_pbr)");
    }
    if (!Visit(t->second.upstreamNode)) return false;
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
    std::string uv = In(k, n, def, in.texcoord);
    if (uv.empty()) {
      if (set < 0 || set > 3) {
        _out.errors.push_back("node " + _pathOf[k].GetString() + ": uvindex " + std::to_string(set) + " is outside 0..3");
        return {};
      }
      uv = "HD_ST" + std::to_string(set);
      _out.texcoordSetsRead |= 1u << set;
    }
    const std::string sampler2d = "t" + std::to_string(k);
    _out.textures.push_back({sampler2d, tex, sampler});
    _decls << "uniform sampler2D " << sampler2d << ";\n";
    _lastUv = uv;
    // Color textures arrive in linear Rec.709 (hardware sRGB decode or CPU conversion) and
    // move to the working space here; raw data (normals, metallic-roughness, occlusion) never does.
    const bool isColor = AsString(Structural(k, n, def, in.colorspace)) != "raw";
    const std::string lookup = "texture(" + sampler2d + ", " + uv + ")";
    return isColor ? "hdToWorking(" + lookup + ")" : lookup;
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
      if (type == types.gltf_image_float) {
        const int ch = AsInt(Structural(k, n, def, in.channel), -1);
        swz = ch == 1 ? ".g" : ch == 2 ? ".b" : ch == 3 ? ".a" : ".r";
      } else if (type == types.gltf_image_color4) {
        swz = "";
        glslOut = "vec4";
      } else {
        swz = ".rgb";
        glslOut = "vec3";
      }
      c << "  " << glslOut << " " << K << "out = " << (tex.empty() ? fallback : "(" + tex + ")" + swz);
      if (!factor.empty()) c << " * " << factor;
      c << ";\n";
    } else if (type == types.gltf_normalmap) {
      const std::string tex = Sample(k, n, def);
      if (tex.empty()) {
        c << "  vec3 " << K << "out = HD_NG;\n";  // no map: the geometric normal
      } else {
        _out.usesNormalMap = true;
        const std::string scale = In(k, n, def, in.normal_scale);
        c << "  vec3 " << K << "tn = (" << tex << ").rgb * 2.0 - 1.0;\n";
        c << "  " << K << "tn.xy *= " << scale << ";\n";
        c << "  vec3 " << K << "out = hdPerturbNormal(HD_NG, v_position, " << _lastUv << ", " << K << "tn);\n";
      }
    } else if (type == types.extract_vector3) {
      const int index = AsInt(Structural(k, n, def, in.index), 0);
      if (index < 0 || index > 2) return Fail("node " + _pathOf[k].GetString() + ": extract index outside 0..2");
      c << "  float " << K << "out = (" << In(k, n, def, in.in) << ")[" << index << "];\n";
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
      const std::string normal = In(k, n, def, in.normal);
      c << "  s.baseColor = " << In(k, n, def, in.base_color) << ";\n";
      c << "  s.alpha = " << In(k, n, def, in.alpha) << ";\n";
      c << "  s.metallic = " << In(k, n, def, in.metallic) << ";\n";
      c << "  s.roughness = " << In(k, n, def, in.roughness) << ";\n";
      c << "  s.normal = " << (normal.empty() ? "HD_NG" : "normalize(" + normal + ")") << ";\n";
      c << "  s.occlusion = " << In(k, n, def, in.occlusion) << ";\n";
      c << "  s.emissive = " << In(k, n, def, in.emissive) << " * " << In(k, n, def, in.emissive_strength) << ";\n";
      c << "  s.alphaCutoff = " << In(k, n, def, in.alpha_cutoff) << ";\n";
      c << "  s.ior = " << In(k, n, def, in.ior) << ";\n";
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
};

// The glTF 2.0 BRDF (Appendix B) and lighting, shared by every program.
const char* kLightingGlsl = R"GLSL(
const float HD_PI = 3.14159265358979;
struct SurfaceInputs {
  vec3 baseColor; float alpha; float metallic; float roughness; vec3 normal;
  float occlusion; vec3 emissive; float alphaCutoff; float ior;
};
uniform int u_lightCount;
uniform int u_lightType[HD_MAX_LIGHTS];      // 0 directional, 1 point, 2 spot
uniform vec3 u_lightColor[HD_MAX_LIGHTS];    // linear color * intensity
uniform vec3 u_lightPosition[HD_MAX_LIGHTS]; // camera-relative world position
uniform vec3 u_lightDirection[HD_MAX_LIGHTS];// world direction the light travels
uniform float u_lightRange[HD_MAX_LIGHTS];   // 0 = infinite
uniform vec2 u_lightCone[HD_MAX_LIGHTS];     // spot: (scale, offset) on cos(angle)
uniform vec3 u_envSky;      // in the working space
uniform vec3 u_envGround;
uniform float u_envIntensity;
uniform mat3 u_toWorking;   // linear Rec.709 -> working space
vec4 hdToWorking(vec4 c) { return vec4(u_toWorking * c.rgb, c.a); }

// Default environment: sky over ground; `blur` widens the horizon for rough reflections.
vec3 hdEnvironment(vec3 dir, float blur) {
  return u_envIntensity * mix(u_envGround, u_envSky, smoothstep(-blur, blur, dir.y));
}
// Cosine-convolved two-color sphere: exact irradiance / pi for a hard horizon.
vec3 hdEnvironmentIrradiance(vec3 n) {
  return u_envIntensity * mix(u_envGround, u_envSky, 0.5 + 0.5 * n.y);
}
// Analytic fit of the split-sum DFG terms (scale, bias) for GGX (Karis 2014, mobile fit).
vec2 hdEnvBrdfApprox(float NdotV, float roughness) {
  const vec4 c0 = vec4(-1.0, -0.0275, -0.572, 0.022);
  const vec4 c1 = vec4(1.0, 0.0425, 1.04, -0.04);
  vec4 r = roughness * c0 + c1;
  float a004 = min(r.x * r.x, exp2(-9.28 * NdotV)) * r.x + r.y;
  return vec2(-1.04, 1.04) * a004 + r.zw;
}
// Trowbridge-Reitz / GGX distribution, alpha = roughness^2.
float hdD(float NdotH, float alpha) {
  float a2 = alpha * alpha;
  float f = (NdotH * NdotH) * (a2 - 1.0) + 1.0;
  return a2 / (HD_PI * f * f);
}
// Height-correlated Smith visibility V = G / (4 NdotL NdotV).
float hdV(float NdotL, float NdotV, float alpha) {
  float a2 = alpha * alpha;
  float gv = NdotL * sqrt(NdotV * NdotV * (1.0 - a2) + a2);
  float gl = NdotV * sqrt(NdotL * NdotL * (1.0 - a2) + a2);
  float d = gv + gl;
  return d > 0.0 ? 0.5 / d : 0.0;
}
vec3 hdShade(SurfaceInputs s, vec3 p) {
  vec3 n = s.normal;
  vec3 v = normalize(-p);
  float NdotV = max(dot(n, v), 1e-4);
  // Roughness floor keeps D finite; documented in docs/materials.md.
  float roughness = clamp(s.roughness, 0.03, 1.0);
  float alpha = roughness * roughness;
  float metallic = clamp(s.metallic, 0.0, 1.0);
  float f0d = pow((s.ior - 1.0) / (s.ior + 1.0), 2.0);
  vec3 f0 = mix(vec3(f0d), s.baseColor, metallic);
  vec3 cdiff = mix(s.baseColor, vec3(0.0), metallic);
  vec3 color = vec3(0.0);
  for (int i = 0; i < u_lightCount && i < HD_MAX_LIGHTS; ++i) {
    vec3 l;
    float atten = 1.0;
    if (u_lightType[i] == 0) {
      l = -u_lightDirection[i];
    } else {
      vec3 d = u_lightPosition[i] - p;
      float dist2 = max(dot(d, d), 1e-8);
      float dist = sqrt(dist2);
      l = d / dist;
      // KHR_lights_punctual range window: clamp(1 - (d/range)^4, 0, 1) / d^2.
      atten = 1.0 / dist2;
      if (u_lightRange[i] > 0.0) atten *= clamp(1.0 - pow(dist / u_lightRange[i], 4.0), 0.0, 1.0);
      if (u_lightType[i] == 2) {
        float cd = dot(u_lightDirection[i], -l);
        float a = clamp(cd * u_lightCone[i].x + u_lightCone[i].y, 0.0, 1.0);
        atten *= a * a;
      }
    }
    float NdotL = dot(n, l);
    if (NdotL <= 0.0) continue;
    vec3 h = normalize(l + v);
    float NdotH = max(dot(n, h), 0.0);
    float VdotH = max(dot(v, h), 0.0);
    vec3 F = f0 + (1.0 - f0) * pow(1.0 - VdotH, 5.0);
    vec3 diffuse = (1.0 - F) * cdiff / HD_PI;
    vec3 specular = F * hdD(NdotH, alpha) * hdV(NdotL, NdotV, alpha);
    color += (diffuse + specular) * u_lightColor[i] * atten * NdotL;
  }
  // Indirect light from the environment; occlusion applies to it only (as the Khronos
  // Sample Renderer does).
  vec2 ab = hdEnvBrdfApprox(NdotV, roughness);
  vec3 r = reflect(-v, n);
  vec3 ambient = cdiff * hdEnvironmentIrradiance(n) + hdEnvironment(r, max(roughness, 0.02)) * (f0 * ab.x + ab.y);
  color += ambient * s.occlusion;
  return color + s.emissive;
}
// Normal mapping without tangent attributes: a tangent frame from screen-space derivatives
// of position and UV, bitangent = cross(N, T) as glTF defines it.
vec3 hdPerturbNormal(vec3 n, vec3 p, vec2 uv, vec3 tn) {
  vec3 dp1 = dFdx(p), dp2 = dFdy(p);
  vec2 duv1 = dFdx(uv), duv2 = dFdy(uv);
  float det = duv1.x * duv2.y - duv2.x * duv1.y;
  vec3 t = (dp1 * duv2.y - dp2 * duv1.y) * (det == 0.0 ? 0.0 : 1.0 / det);
  t = t - n * dot(n, t);
  float len = length(t);
  if (len < 1e-12) return n;
  t /= len;
  vec3 b = cross(n, t);
  return normalize(mat3(t, b, n) * tn);
}
)GLSL";

}  // namespace

std::uint32_t PrimFeatures::Bits() const {
  return (hasNormals ? 1u : 0u) | (hasColor0 ? 2u : 0u) | (doubleSided ? 4u : 0u) | ((texcoordSets & 0xFu) << 4);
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

ShaderSources GenerateShaders(const CompiledNetwork& net, const PrimFeatures& prim) {
  const std::uint32_t sets = UsedTexcoordSets(net, prim);
  // COLOR_0 multiplies base color per the spec whenever the primitive has it.
  const bool color0 = prim.hasColor0;
  std::ostringstream vs, fs;
  vs << "#version 410 core\n"
     << "layout(location = 0) in vec3 a_position;\n"
     << (prim.hasNormals ? "layout(location = 1) in vec3 a_normal;\n" : "")
     << (color0 ? "layout(location = 2) in vec4 a_color0;\n" : "");
  for (int s = 0; s < 4; ++s) {
    if (sets & (1u << s)) vs << "layout(location = " << 3 + s << ") in vec2 a_st" << s << ";\n";
  }
  vs << "uniform mat4 u_modelRelative;  // object -> camera-relative world\n"
     << "uniform mat3 u_toWorking;  // linear Rec.709 -> working space (COLOR_0 is linear Rec.709)\n"
     << "uniform mat3 u_normalMatrix;\n"
     << "uniform mat4 u_viewRotationProjection;\n"
     << "out vec3 v_position;\n"
     << (prim.hasNormals ? "out vec3 v_normal;\n" : "") << (color0 ? "out vec4 v_color0;\n" : "");
  for (int s = 0; s < 4; ++s) {
    if (sets & (1u << s)) vs << "out vec2 v_st" << s << ";\n";
  }
  vs << "void main() {\n"
     << "  vec4 p = u_modelRelative * vec4(a_position, 1.0);\n"
     << "  v_position = p.xyz;\n"
     << (prim.hasNormals ? "  v_normal = u_normalMatrix * a_normal;\n" : "") << (color0 ? "  v_color0 = vec4(u_toWorking * a_color0.rgb, a_color0.a);\n" : "");
  for (int s = 0; s < 4; ++s) {
    if (sets & (1u << s)) vs << "  v_st" << s << " = a_st" << s << ";\n";
  }
  vs << "  gl_Position = u_viewRotationProjection * p;\n}\n";

  const std::size_t split = net.surfaceCode.find('\x1f');
  const std::string decls = split == std::string::npos ? std::string() : net.surfaceCode.substr(0, split);
  const std::string body = split == std::string::npos ? net.surfaceCode : net.surfaceCode.substr(split + 1);
  fs << "#version 410 core\n#define HD_MAX_LIGHTS " << kMaxLights << "\n"
     << "in vec3 v_position;\n"
     << (prim.hasNormals ? "in vec3 v_normal;\n" : "") << (color0 ? "in vec4 v_color0;\n" : "");
  for (int s = 0; s < 4; ++s) {
    if (sets & (1u << s)) fs << "in vec2 v_st" << s << ";\n#define HD_ST" << s << " v_st" << s << "\n";
    else fs << "#define HD_ST" << s << " vec2(0.0)\n";
  }
  fs << "#define HD_COLOR0 " << (color0 ? "v_color0" : "vec4(1.0)") << "\n"
     << "layout(location = 0) out vec4 o_color;\n"
     << "layout(location = 1) out vec4 o_normal;\n"
     << "layout(location = 2) out int o_primId;\n"
     << "uniform int u_primId;\n"
     << kLightingGlsl << decls << "void main() {\n";
  // Geometric normal: interpolated, or flat from derivatives when NORMAL is absent (§3.7.2.1);
  // back faces of double-sided materials flip it (§3.9.6).
  if (prim.hasNormals) fs << "  vec3 hdNg = normalize(v_normal);\n";
  else fs << "  vec3 hdNg = normalize(cross(dFdx(v_position), dFdy(v_position)));\n";
  if (prim.doubleSided) fs << "  if (!gl_FrontFacing) hdNg = -hdNg;\n";
  fs << "#define HD_NG hdNg\n"
     << "  SurfaceInputs s;\n"
     << body;
  if (color0) fs << "  s.baseColor *= v_color0.rgb;\n  s.alpha *= v_color0.a;\n";
  if (net.alphaMode == 1) fs << "  if (s.alpha < s.alphaCutoff) discard;\n  s.alpha = 1.0;\n";
  else if (net.alphaMode == 0) fs << "  s.alpha = 1.0;\n";
  if (net.unlit) fs << "  vec3 c = s.baseColor;\n";
  else fs << "  vec3 c = hdShade(s, v_position);\n";
  if (net.alphaMode == 2) fs << "  o_color = vec4(c * s.alpha, s.alpha);  // premultiplied\n";
  else fs << "  o_color = vec4(c, 1.0);\n";
  fs << "  o_normal = vec4(s.normal, 1.0);\n  o_primId = u_primId;\n}\n";
  return {vs.str(), fs.str()};
}

}  // namespace hdgltf::gl
