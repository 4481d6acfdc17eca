#include "materialTranslator.h"

#include <algorithm>

#include <tiny_gltf.h>

#include "hdgltf/schema/tokens.h"

namespace hdgltf::gltf {
namespace {

// glTF sampler wrap enums (§5.26) -> MaterialX address modes.
std::string AddressMode(int wrap) {
  switch (wrap) {
    case TINYGLTF_TEXTURE_WRAP_CLAMP_TO_EDGE: return "clamp";
    case TINYGLTF_TEXTURE_WRAP_MIRRORED_REPEAT: return "mirror";
    default: return "periodic";
  }
}

// A glTF textureInfo (core or extension), with its KHR_texture_transform if any.
struct TexRef {
  int index = -1;
  int texCoord = 0;
  const tinygltf::Value* transform = nullptr;
};
const tinygltf::Value* TransformOf(const tinygltf::ExtensionMap& ext) {
  auto it = ext.find("KHR_texture_transform");
  return it == ext.end() ? nullptr : &it->second;
}
TexRef Ref(const tinygltf::TextureInfo& t) { return {t.index, t.texCoord, TransformOf(t.extensions)}; }
TexRef Ref(const tinygltf::NormalTextureInfo& t) { return {t.index, t.texCoord, TransformOf(t.extensions)}; }
TexRef Ref(const tinygltf::OcclusionTextureInfo& t) { return {t.index, t.texCoord, TransformOf(t.extensions)}; }
TexRef Ref(const tinygltf::Value& v) {
  TexRef r;
  if (!v.IsObject() || !v.Get("index").IsInt()) return r;
  r.index = v.Get("index").GetNumberAsInt();
  if (v.Get("texCoord").IsInt()) r.texCoord = v.Get("texCoord").GetNumberAsInt();
  const tinygltf::Value& ext = v.Get("extensions");
  if (ext.IsObject() && ext.Has("KHR_texture_transform")) r.transform = &ext.Get("KHR_texture_transform");
  return r;
}

class MetallicRoughnessTranslator : public MaterialTranslator {
 public:
  explicit MetallicRoughnessTranslator(std::string file) : _file(std::move(file)) {}

  MaterialNetwork Translate(const tinygltf::Model& model, int materialIndex, const PrimPath& path,
                            const TextureResolver& textures, std::vector<Diagnostic>& diagnostics) override {
    const auto& n = NodeTypeTokens();
    const auto& in = NodeInputTokens();
    MaterialNetwork net;
    const PrimPath surfacePath = path.AppendChild("surface");
    MaterialNode& surface = net.nodes[surfacePath];
    surface.nodeTypeId = n.gltf_pbr;
    net.terminals[MaterialTerminalTokens().surface] = {surfacePath, in.out};
    if (materialIndex < 0) return net;  // gltf_pbr defaults are the spec's default material

    const tinygltf::Material& m = model.materials[materialIndex];
    const std::string mptr = "/materials/" + std::to_string(materialIndex);
    const auto& pbr = m.pbrMetallicRoughness;
    glm::vec4 baseFactor(1.0f);
    for (int i = 0; i < 4 && i < int(pbr.baseColorFactor.size()); ++i) baseFactor[i] = float(pbr.baseColorFactor[i]);

    // Adds a texture node of `type` reading glTF texture `ref`; KHR_texture_transform maps
    // onto the node's place2d inputs (docs/materials.md derives the mapping).
    auto addTexture = [&](const char* name, const Token& type, const TexRef& ref, const Token& colorSpace,
                          const std::string& ptr) -> PrimPath {
      const PrimPath tex = textures(ref.index, colorSpace, ptr);
      if (tex.IsEmpty()) return {};
      const PrimPath nodePath = path.AppendChild(name);
      MaterialNode& node = net.nodes[nodePath];
      node.nodeTypeId = type;
      node.parameters[in.file] = tex;
      int texCoord = ref.texCoord;
      node.parameters[in.colorspace] = colorSpace.GetString();
      // An image that fails to decode reads as white, so the factor alone remains.
      if (type == n.gltf_colorimage) node.parameters[in.default_] = glm::vec4(1.0f);
      else if (type == n.gltf_image_float) node.parameters[in.default_] = 1.0f;
      else if (type == n.gltf_image_color3 || type == n.gltf_image_vector3) node.parameters[in.default_] = glm::vec3(1.0f);
      if (ref.transform && ref.transform->IsObject()) {
        const tinygltf::Value& x = *ref.transform;
        glm::vec2 offset(0.0f), scale(1.0f);
        float rotation = 0.0f;
        auto vec2 = [](const tinygltf::Value& v, glm::vec2 fallback) {
          if (!v.IsArray() || v.ArrayLen() != 2 || !v.Get(0).IsNumber() || !v.Get(1).IsNumber()) return fallback;
          return glm::vec2(float(v.Get(0).GetNumberAsDouble()), float(v.Get(1).GetNumberAsDouble()));
        };
        offset = vec2(x.Get("offset"), offset);
        scale = vec2(x.Get("scale"), scale);
        if (x.Get("rotation").IsNumber()) rotation = float(x.Get("rotation").GetNumberAsDouble());
        if (x.Get("texCoord").IsInt()) texCoord = x.Get("texCoord").GetNumberAsInt();
        // KHR: uv' = T(offset) R(rotation) S(scale) uv in glTF's v-down space.
        // place2d (SRT, pivot (0,1), MaterialX v-up space) gives the same uv' with
        // scale' = 1/scale, rotate' = -degrees(rotation), offset' = (-offset.x, offset.y).
        auto inverse = [&](float v, const char* axis) {
          if (v != 0.0f) return 1.0f / v;
          diagnostics.push_back({Severity::Warning, std::string("KHR_texture_transform scale ") + axis + " is 0", _file,
                                 ptr + "/extensions/KHR_texture_transform/scale"});
          return 1e30f;
        };
        node.parameters[in.pivot] = glm::vec2(0.0f, 1.0f);
        node.parameters[in.scale] = glm::vec2(inverse(scale.x, "x"), inverse(scale.y, "y"));
        node.parameters[in.rotate] = -rotation * 57.29577951308232f;
        node.parameters[in.offset] = glm::vec2(-offset.x, offset.y);
        node.parameters[in.operationorder] = 0;
      }
      node.parameters[in.uvindex] = texCoord;
      const tinygltf::Texture& t = model.textures[ref.index];
      if (t.sampler >= 0 && std::size_t(t.sampler) < model.samplers.size()) {
        const tinygltf::Sampler& s = model.samplers[t.sampler];
        node.parameters[in.uaddressmode] = AddressMode(s.wrapS);
        node.parameters[in.vaddressmode] = AddressMode(s.wrapT);
        node.parameters[in.filtertype] =
            std::string(s.magFilter == TINYGLTF_TEXTURE_FILTER_NEAREST ? "closest" : "linear");
        // minFilter: nearest/linear within a level, and how (whether) mip levels are used.
        // Undefined (-1) reads as LINEAR_MIPMAP_LINEAR, the common viewer choice.
        const int minf = s.minFilter;
        const bool minNearest = minf == TINYGLTF_TEXTURE_FILTER_NEAREST || minf == TINYGLTF_TEXTURE_FILTER_NEAREST_MIPMAP_NEAREST ||
                                minf == TINYGLTF_TEXTURE_FILTER_NEAREST_MIPMAP_LINEAR;
        const char* mip = minf == TINYGLTF_TEXTURE_FILTER_NEAREST || minf == TINYGLTF_TEXTURE_FILTER_LINEAR ? "none"
                          : minf == TINYGLTF_TEXTURE_FILTER_NEAREST_MIPMAP_NEAREST || minf == TINYGLTF_TEXTURE_FILTER_LINEAR_MIPMAP_NEAREST
                              ? "closest"
                              : "linear";
        node.parameters[in.minfilter] = std::string(minNearest ? "closest" : "linear");
        node.parameters[in.mipfilter] = std::string(mip);
      }
      const std::string setName = "st" + std::to_string(texCoord);
      if (std::find(net.primvars.begin(), net.primvars.end(), Token(setName)) == net.primvars.end()) {
        net.primvars.push_back(Token(setName));
      }
      return nodePath;
    };
    auto connect = [&](MaterialNode& node, const Token& input, const PrimPath& up, const Token& output) {
      node.inputConnections[input] = {MaterialConnection{up, output}};
    };
    const auto& cs = ColorSpaceTokens();
    // KHR_materials_pbrSpecularGlossiness replaces the metallic-roughness inputs (a client
    // that supports it renders with it, the extension's best practices): see `if (specGloss)` below.
    const auto sgIt = m.extensions.find("KHR_materials_pbrSpecularGlossiness");
    const bool specGloss = sgIt != m.extensions.end() && sgIt->second.IsObject();

    // Base color: factor × texture (sRGB) × COLOR_0 (glTF §3.9.2).
    if (pbr.baseColorTexture.index >= 0 && !specGloss) {
      const PrimPath tex = addTexture("base_color_texture", n.gltf_colorimage, Ref(pbr.baseColorTexture), cs.srgb_texture,
                                      mptr + "/pbrMetallicRoughness/baseColorTexture");
      if (!tex.IsEmpty()) {
        net.nodes[tex].parameters[in.color] = baseFactor;
        connect(net.nodes[surfacePath], in.base_color, tex, in.outcolor);
        connect(net.nodes[surfacePath], in.alpha, tex, in.outa);
      }
    }
    MaterialNode& s = net.nodes[surfacePath];
    if (!s.inputConnections.count(in.base_color)) {
      s.parameters[in.base_color] = glm::vec3(baseFactor);
      s.parameters[in.alpha] = baseFactor.a;
    }
    s.parameters[in.metallic] = float(pbr.metallicFactor);
    s.parameters[in.roughness] = float(pbr.roughnessFactor);

    // metallicRoughness: roughness = G, metallic = B, each times its factor (§3.9.2).
    if (pbr.metallicRoughnessTexture.index >= 0 && !specGloss) {
      const PrimPath tex = addTexture("metallic_roughness_texture", n.gltf_image_vector3, Ref(pbr.metallicRoughnessTexture), cs.raw,
                                      mptr + "/pbrMetallicRoughness/metallicRoughnessTexture");
      if (!tex.IsEmpty()) {
        struct Channel {
          const char* extract;
          const char* multiply;
          int index;
          double factor;
          Token input;
        };
        for (const Channel& c : {Channel{"metallic_channel", "metallic_factor", 2, pbr.metallicFactor, in.metallic},
                                 Channel{"roughness_channel", "roughness_factor", 1, pbr.roughnessFactor, in.roughness}}) {
          const PrimPath ex = path.AppendChild(c.extract), mul = path.AppendChild(c.multiply);
          net.nodes[ex].nodeTypeId = n.extract_vector3;
          net.nodes[ex].parameters[in.index] = c.index;
          connect(net.nodes[ex], in.in, tex, in.out);
          net.nodes[mul].nodeTypeId = n.multiply_float;
          net.nodes[mul].parameters[in.in2] = float(c.factor);
          connect(net.nodes[mul], in.in1, ex, in.out);
          connect(net.nodes[surfacePath], c.input, mul, in.out);
          net.nodes[surfacePath].parameters.erase(c.input);
        }
      }
    }

    if (specGloss) {
      // The extension's BRDF inputs c_diff = diffuse.rgb (1 - max(F0)), F0 = specular and
      // alpha = (1 - glossiness)^2, as the surface's dielectric: metallic 0, specular weight 1
      // (f90 = 1), IOR 1.5 and specular_color = F0 / 0.04, so that min(0.04 specular_color, 1)
      // = F0 (exact in float: 0.2f^2 * 25 rounds to 1), roughness = 1 - glossiness. Both
      // textures are sRGB in RGB; the glossiness in A is linear, as is diffuse alpha.
      const tinygltf::Value& sg = sgIt->second;
      const std::string sgPtr = mptr + "/extensions/KHR_materials_pbrSpecularGlossiness";
      auto number = [](const tinygltf::Value& v, float fallback) { return v.IsNumber() ? float(v.GetNumberAsDouble()) : fallback; };
      glm::vec4 diffuse(1.0f);
      glm::vec3 specular(1.0f);
      const tinygltf::Value& df = sg.Get("diffuseFactor");
      for (int i = 0; i < 4 && df.IsArray() && df.ArrayLen() == 4; ++i) diffuse[i] = number(df.Get(i), 1.0f);
      const tinygltf::Value& sf = sg.Get("specularFactor");
      for (int i = 0; i < 3 && sf.IsArray() && sf.ArrayLen() == 3; ++i) specular[i] = number(sf.Get(i), 1.0f);
      const float glossiness = number(sg.Get("glossinessFactor"), 1.0f);
      constexpr float kF0ToSpecularColor = 25.0f;  // 1 / ((1.5 - 1) / (1.5 + 1))^2
      auto node = [&](const char* name, const Token& type) {
        const PrimPath p = path.AppendChild(name);
        net.nodes[p].nodeTypeId = type;
        return p;
      };
      PrimPath sgTex, diffuseTex;
      if (TexRef ref = Ref(sg.Get("specularGlossinessTexture")); ref.index >= 0) {
        sgTex = addTexture("specular_glossiness_texture", n.gltf_colorimage, ref, cs.srgb_texture, sgPtr + "/specularGlossinessTexture");
        if (!sgTex.IsEmpty()) net.nodes[sgTex].parameters[in.color] = glm::vec4(specular, glossiness);
      }
      if (TexRef ref = Ref(sg.Get("diffuseTexture")); ref.index >= 0) {
        diffuseTex = addTexture("diffuse_texture", n.gltf_colorimage, ref, cs.srgb_texture, sgPtr + "/diffuseTexture");
      }
      MaterialNode& sgSurface = net.nodes[surfacePath];
      for (const Token& input : {in.base_color, in.alpha, in.roughness, in.specular_color}) sgSurface.parameters.erase(input);
      sgSurface.parameters[in.metallic] = 0.0f;
      sgSurface.parameters[in.specular] = 1.0f;
      sgSurface.parameters[in.ior] = 1.5f;
      if (sgTex.IsEmpty()) {
        // Factors only: every input is a constant, (1 - max(F0)) folded into the diffuse factor.
        const float keep = 1.0f - std::max(specular.x, std::max(specular.y, specular.z));
        const glm::vec4 base(glm::vec3(diffuse) * keep, diffuse.a);
        if (!diffuseTex.IsEmpty()) {
          net.nodes[diffuseTex].parameters[in.color] = base;
          connect(net.nodes[surfacePath], in.base_color, diffuseTex, in.outcolor);
          connect(net.nodes[surfacePath], in.alpha, diffuseTex, in.outa);
        } else {
          net.nodes[surfacePath].parameters[in.base_color] = glm::vec3(base);
          net.nodes[surfacePath].parameters[in.alpha] = base.a;
        }
        net.nodes[surfacePath].parameters[in.specular_color] = specular * kF0ToSpecularColor;
        net.nodes[surfacePath].parameters[in.roughness] = 1.0f - glossiness;
      } else {
        // Per texel: F0 = specularFactor x texel.rgb, the diffuse kept 1 - max(F0), the
        // roughness 1 - glossinessFactor x texel.a.
        PrimPath channel[3];
        for (int i = 0; i < 3; ++i) {
          channel[i] = node(("specular_channel" + std::to_string(i)).c_str(), n.extract_color3);
          net.nodes[channel[i]].parameters[in.index] = i;
          connect(net.nodes[channel[i]], in.in, sgTex, in.outcolor);
        }
        const PrimPath max01 = node("specular_max01", n.max_float), maxAll = node("specular_max", n.max_float);
        connect(net.nodes[max01], in.in1, channel[0], in.out);
        connect(net.nodes[max01], in.in2, channel[1], in.out);
        connect(net.nodes[maxAll], in.in1, max01, in.out);
        connect(net.nodes[maxAll], in.in2, channel[2], in.out);
        const PrimPath keep = node("diffuse_kept", n.subtract_float);
        net.nodes[keep].parameters[in.in1] = 1.0f;
        connect(net.nodes[keep], in.in2, maxAll, in.out);
        const PrimPath base = node("diffuse_times_kept", n.multiply_color3FA);
        connect(net.nodes[base], in.in2, keep, in.out);
        if (!diffuseTex.IsEmpty()) {
          net.nodes[diffuseTex].parameters[in.color] = diffuse;
          connect(net.nodes[base], in.in1, diffuseTex, in.outcolor);
          connect(net.nodes[surfacePath], in.alpha, diffuseTex, in.outa);
        } else {
          net.nodes[base].parameters[in.in1] = glm::vec3(diffuse);
          net.nodes[surfacePath].parameters[in.alpha] = diffuse.a;
        }
        connect(net.nodes[surfacePath], in.base_color, base, in.out);
        const PrimPath f0 = node("specular_f0", n.multiply_color3FA);
        connect(net.nodes[f0], in.in1, sgTex, in.outcolor);
        net.nodes[f0].parameters[in.in2] = kF0ToSpecularColor;
        connect(net.nodes[surfacePath], in.specular_color, f0, in.out);
        const PrimPath rough = node("roughness_from_glossiness", n.subtract_float);
        net.nodes[rough].parameters[in.in1] = 1.0f;
        connect(net.nodes[rough], in.in2, sgTex, in.outa);
        connect(net.nodes[surfacePath], in.roughness, rough, in.out);
      }
      for (const char* excluded : {"KHR_materials_specular", "KHR_materials_ior"}) {
        if (m.extensions.count(excluded)) {
          diagnostics.push_back({Severity::Warning, std::string(excluded) + " is ignored beside KHR_materials_pbrSpecularGlossiness, which sets F0 itself",
                                 _file, mptr + "/extensions/" + excluded});
        }
      }
    }

    // Normal map (raw), scale multiplies x and y (§3.9.3).
    if (m.normalTexture.index >= 0) {
      const PrimPath tex = addTexture("normal_texture", n.gltf_normalmap, Ref(m.normalTexture), cs.raw, mptr + "/normalTexture");
      if (!tex.IsEmpty()) {
        net.nodes[tex].parameters[in.normal_scale] = float(m.normalTexture.scale);
        connect(net.nodes[surfacePath], in.normal, tex, in.out);
      }
    }
    // Occlusion (raw, R channel): 1 + strength * (texel - 1) = mix(1, texel, strength) (§3.9.4).
    if (m.occlusionTexture.index >= 0) {
      const PrimPath tex = addTexture("occlusion_texture", n.gltf_image_float, Ref(m.occlusionTexture), cs.raw, mptr + "/occlusionTexture");
      if (!tex.IsEmpty()) {
        const PrimPath mix = path.AppendChild("occlusion_strength");
        net.nodes[mix].nodeTypeId = n.mix_float;
        net.nodes[mix].parameters[in.bg] = 1.0f;
        net.nodes[mix].parameters[in.mix] = float(m.occlusionTexture.strength);
        connect(net.nodes[mix], in.fg, tex, in.out);
        connect(net.nodes[surfacePath], in.occlusion, mix, in.out);
      }
    }
    // Emissive: factor × texture (sRGB) × KHR_materials_emissive_strength.
    glm::vec3 emissive(0.0f);
    for (int i = 0; i < 3 && i < int(m.emissiveFactor.size()); ++i) emissive[i] = float(m.emissiveFactor[i]);
    if (m.emissiveTexture.index >= 0) {
      const PrimPath tex = addTexture("emissive_texture", n.gltf_image_color3, Ref(m.emissiveTexture), cs.srgb_texture, mptr + "/emissiveTexture");
      if (!tex.IsEmpty()) {
        net.nodes[tex].parameters[in.factor] = emissive;
        connect(net.nodes[surfacePath], in.emissive, tex, in.out);
      }
    }
    MaterialNode& surf = net.nodes[surfacePath];
    if (!surf.inputConnections.count(in.emissive)) surf.parameters[in.emissive] = emissive;
    if (auto it = m.extensions.find("KHR_materials_emissive_strength"); it != m.extensions.end()) {
      const tinygltf::Value& v = it->second.Get("emissiveStrength");
      if (v.IsNumber()) surf.parameters[in.emissive_strength] = float(v.GetNumberAsDouble());
    }
    if (m.extensions.count("KHR_materials_unlit")) surf.parameters[in.unlit] = true;

    // A factor input of the surface, optionally times one channel of an extension texture.
    auto factorTimesTexture = [&](const tinygltf::Value& ext, const std::string& extPtr, const char* factorName,
                                  float factorDefault, const char* textureName, int channel, const Token& input) {
      const tinygltf::Value& f = ext.Get(factorName);
      const float factor = f.IsNumber() ? float(f.GetNumberAsDouble()) : factorDefault;
      const TexRef ref = Ref(ext.Get(textureName));
      if (ref.index >= 0) {
        const std::string nodeName = std::string(input.GetString()) + "_texture";
        const PrimPath tex = addTexture(nodeName.c_str(), n.gltf_image_float, ref, cs.raw, extPtr + "/" + textureName);
        if (!tex.IsEmpty()) {
          net.nodes[tex].parameters[in.channel] = channel;
          net.nodes[tex].parameters[in.factor] = factor;
          connect(net.nodes[surfacePath], input, tex, in.out);
          return;
        }
      }
      net.nodes[surfacePath].parameters[input] = factor;
    };
    // A color input of the surface: a color factor, optionally times an sRGB texture's RGB.
    auto colorTimesTexture = [&](const tinygltf::Value& ext, const std::string& extPtr, const char* factorName,
                                 glm::vec3 color, const char* textureName, const Token& input) {
      const tinygltf::Value& cf = ext.Get(factorName);
      if (cf.IsArray() && cf.ArrayLen() == 3) {
        for (int i = 0; i < 3; ++i) color[i] = float(cf.Get(i).GetNumberAsDouble());
      }
      const TexRef ref = Ref(ext.Get(textureName));
      PrimPath tex;
      if (ref.index >= 0) {
        const std::string nodeName = std::string(input.GetString()) + "_texture";
        tex = addTexture(nodeName.c_str(), n.gltf_image_color3, ref, cs.srgb_texture, extPtr + "/" + textureName);
      }
      if (!tex.IsEmpty()) {
        net.nodes[tex].parameters[in.factor] = color;
        connect(net.nodes[surfacePath], input, tex, in.out);
      } else {
        net.nodes[surfacePath].parameters[input] = color;
      }
    };
    // KHR_materials_ior: the dielectric F0 = ((ior - 1) / (ior + 1))^2.
    if (auto it = m.extensions.find("KHR_materials_ior"); it != m.extensions.end() && !specGloss) {
      const tinygltf::Value& v = it->second.Get("ior");
      if (v.IsNumber()) surf.parameters[in.ior] = float(v.GetNumberAsDouble());
    }
    // KHR_materials_specular: weight = specularFactor * specularTexture.a (raw); F0 color =
    // specularColorFactor * specularColorTexture.rgb (sRGB).
    if (auto it = m.extensions.find("KHR_materials_specular"); it != m.extensions.end() && !specGloss) {
      const std::string extPtr = mptr + "/extensions/KHR_materials_specular";
      factorTimesTexture(it->second, extPtr, "specularFactor", 1.0f, "specularTexture", 3, in.specular);
      colorTimesTexture(it->second, extPtr, "specularColorFactor", glm::vec3(1.0f), "specularColorTexture", in.specular_color);
    }
    // KHR_materials_sheen: color = sheenColorFactor * sheenColorTexture.rgb (sRGB), roughness =
    // sheenRoughnessFactor * sheenRoughnessTexture.a (raw).
    if (auto it = m.extensions.find("KHR_materials_sheen"); it != m.extensions.end()) {
      const std::string extPtr = mptr + "/extensions/KHR_materials_sheen";
      colorTimesTexture(it->second, extPtr, "sheenColorFactor", glm::vec3(0.0f), "sheenColorTexture", in.sheen_color);
      factorTimesTexture(it->second, extPtr, "sheenRoughnessFactor", 0.0f, "sheenRoughnessTexture", 3, in.sheen_roughness);
    }
    // KHR_materials_iridescence: strength = iridescenceFactor * iridescenceTexture.r, the film's
    // IOR, thickness (nm) = mix(minimum, maximum, iridescenceThicknessTexture.g), or the maximum
    // without that texture (both textures linear).
    if (auto it = m.extensions.find("KHR_materials_iridescence"); it != m.extensions.end() && !specGloss) {
      const std::string extPtr = mptr + "/extensions/KHR_materials_iridescence";
      const tinygltf::Value& ext = it->second;
      auto number = [&](const char* name, float fallback) {
        const tinygltf::Value& v = ext.Get(name);
        return v.IsNumber() ? float(v.GetNumberAsDouble()) : fallback;
      };
      factorTimesTexture(ext, extPtr, "iridescenceFactor", 0.0f, "iridescenceTexture", 0, in.iridescence);
      net.nodes[surfacePath].parameters[in.iridescence_ior] = number("iridescenceIor", 1.3f);
      const float thinnest = number("iridescenceThicknessMinimum", 100.0f);
      const float thickest = number("iridescenceThicknessMaximum", 400.0f);
      const TexRef ref = Ref(ext.Get("iridescenceThicknessTexture"));
      PrimPath tex;
      if (ref.index >= 0) {
        tex = addTexture("iridescence_thickness_texture", n.gltf_image_float, ref, cs.raw, extPtr + "/iridescenceThicknessTexture");
      }
      if (!tex.IsEmpty()) {
        net.nodes[tex].parameters[in.channel] = 1;
        const PrimPath range = path.AppendChild("iridescence_thickness_range");
        net.nodes[range].nodeTypeId = n.mix_float;
        net.nodes[range].parameters[in.bg] = thinnest;
        net.nodes[range].parameters[in.fg] = thickest;
        connect(net.nodes[range], in.mix, tex, in.out);
        connect(net.nodes[surfacePath], in.iridescence_thickness, range, in.out);
      } else {
        net.nodes[surfacePath].parameters[in.iridescence_thickness] = thickest;
      }
    }
    // KHR_materials_anisotropy: strength = anisotropyStrength * anisotropyTexture.b; the
    // direction's angle = anisotropyRotation, plus, with the texture, atan2 of its (2 rg - 1)
    // (the direction in the tangent frame, linear), as MaterialX's gltf_anisotropy_image does.
    if (auto it = m.extensions.find("KHR_materials_anisotropy"); it != m.extensions.end() && !specGloss) {
      const std::string extPtr = mptr + "/extensions/KHR_materials_anisotropy";
      const tinygltf::Value& ext = it->second;
      factorTimesTexture(ext, extPtr, "anisotropyStrength", 0.0f, "anisotropyTexture", 2, in.anisotropy_strength);
      const tinygltf::Value& rv = ext.Get("anisotropyRotation");
      const float rotation = rv.IsNumber() ? float(rv.GetNumberAsDouble()) : 0.0f;
      const TexRef ref = Ref(ext.Get("anisotropyTexture"));
      PrimPath tex;
      if (ref.index >= 0) tex = addTexture("anisotropy_direction_texture", n.gltf_image_vector3, ref, cs.raw, extPtr + "/anisotropyTexture");
      if (!tex.IsEmpty()) {
        auto node = [&](const std::string& name, const Token& type) {
          const PrimPath p = path.AppendChild(name);
          net.nodes[p].nodeTypeId = type;
          return p;
        };
        PrimPath axis[2];
        for (int i = 0; i < 2; ++i) {
          const std::string c = i == 0 ? "x" : "y";
          const PrimPath ex = node("anisotropy_direction_" + c, n.extract_vector3);
          net.nodes[ex].parameters[in.index] = i;
          connect(net.nodes[ex], in.in, tex, in.out);
          const PrimPath twice = node("anisotropy_direction_" + c + "_scaled", n.multiply_float);
          net.nodes[twice].parameters[in.in2] = 2.0f;
          connect(net.nodes[twice], in.in1, ex, in.out);
          axis[i] = node("anisotropy_direction_" + c + "_signed", n.subtract_float);
          net.nodes[axis[i]].parameters[in.in2] = 1.0f;
          connect(net.nodes[axis[i]], in.in1, twice, in.out);
        }
        const PrimPath angle = node("anisotropy_direction_angle", n.atan2_float);
        connect(net.nodes[angle], in.inx, axis[0], in.out);
        connect(net.nodes[angle], in.iny, axis[1], in.out);
        const PrimPath rotated = node("anisotropy_rotation", n.add_float);
        net.nodes[rotated].parameters[in.in2] = rotation;
        connect(net.nodes[rotated], in.in1, angle, in.out);
        connect(net.nodes[surfacePath], in.anisotropy_rotation, rotated, in.out);
      } else {
        net.nodes[surfacePath].parameters[in.anisotropy_rotation] = rotation;
      }
    }
    // KHR_materials_transmission: transmission = transmissionFactor * transmissionTexture.r
    // (linear). KHR_materials_volume: thickness = thicknessFactor * thicknessTexture.g (the
    // node's units), attenuationDistance (absent: +infinity, written as 0) and attenuationColor.
    // KHR_materials_dispersion: dispersion. Volume and dispersion act only with transmission.
    if (auto it = m.extensions.find("KHR_materials_transmission"); it != m.extensions.end()) {
      factorTimesTexture(it->second, mptr + "/extensions/KHR_materials_transmission", "transmissionFactor", 0.0f,
                         "transmissionTexture", 0, in.transmission);
    }
    if (auto it = m.extensions.find("KHR_materials_volume"); it != m.extensions.end()) {
      const std::string extPtr = mptr + "/extensions/KHR_materials_volume";
      const tinygltf::Value& ext = it->second;
      factorTimesTexture(ext, extPtr, "thicknessFactor", 0.0f, "thicknessTexture", 1, in.thickness);
      const tinygltf::Value& d = ext.Get("attenuationDistance");
      if (d.IsNumber()) {
        const double distance = d.GetNumberAsDouble();
        if (distance > 0.0) {
          surf.parameters[in.attenuation_distance] = float(distance);
        } else {
          diagnostics.push_back({Severity::Warning, "KHR_materials_volume attenuationDistance must be > 0; no attenuation", _file,
                                 extPtr + "/attenuationDistance"});
        }
      }
      colorTimesTexture(ext, extPtr, "attenuationColor", glm::vec3(1.0f), "", in.attenuation_color);
    }
    if (auto it = m.extensions.find("KHR_materials_dispersion"); it != m.extensions.end()) {
      const tinygltf::Value& d = it->second.Get("dispersion");
      if (d.IsNumber()) surf.parameters[in.dispersion] = float(std::max(0.0, d.GetNumberAsDouble()));
    }
    // KHR_materials_clearcoat: layer weight (R), roughness (G), its own normal map.
    if (auto it = m.extensions.find("KHR_materials_clearcoat"); it != m.extensions.end()) {
      const std::string extPtr = mptr + "/extensions/KHR_materials_clearcoat";
      factorTimesTexture(it->second, extPtr, "clearcoatFactor", 0.0f, "clearcoatTexture", 0, in.clearcoat);
      factorTimesTexture(it->second, extPtr, "clearcoatRoughnessFactor", 0.0f, "clearcoatRoughnessTexture", 1,
                         in.clearcoat_roughness);
      const tinygltf::Value& nt = it->second.Get("clearcoatNormalTexture");
      const TexRef ref = Ref(nt);
      if (ref.index >= 0) {
        const PrimPath tex = addTexture("clearcoat_normal_texture", n.gltf_normalmap, ref, cs.raw, extPtr + "/clearcoatNormalTexture");
        if (!tex.IsEmpty()) {
          net.nodes[tex].parameters[in.normal_scale] = nt.Get("scale").IsNumber() ? float(nt.Get("scale").GetNumberAsDouble()) : 1.0f;
          connect(net.nodes[surfacePath], in.clearcoat_normal, tex, in.out);
        }
      }
    }

    // Alpha (§3.9.5): OPAQUE ignores alpha; MASK compares with alphaCutoff; BLEND composites.
    int alphaMode = 0;
    if (m.alphaMode == "MASK") alphaMode = 1;
    else if (m.alphaMode == "BLEND") alphaMode = 2;
    else if (m.alphaMode != "OPAQUE" && !m.alphaMode.empty()) {
      diagnostics.push_back({Severity::Warning, "unknown alphaMode '" + m.alphaMode + "', using OPAQUE", _file, mptr + "/alphaMode"});
    }
    surf.parameters[in.alpha_mode] = alphaMode;
    surf.parameters[in.alpha_cutoff] = float(m.alphaCutoff);
    return net;
  }

 private:
  std::string _file;
};

}  // namespace

std::unique_ptr<MaterialTranslator> CreateMetallicRoughnessTranslator(const std::string& file) {
  return std::make_unique<MetallicRoughnessTranslator>(file);
}

}  // namespace hdgltf::gltf
