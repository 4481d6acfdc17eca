#include "materialTranslator.h"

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

    // Adds a texture node of `type` reading glTF texture `info` and connects `output`.
    auto addTexture = [&](const char* name, const Token& type, int textureIndex, int texCoord, const Token& colorSpace,
                          const std::string& ptr) -> PrimPath {
      const PrimPath tex = textures(textureIndex, colorSpace, ptr);
      if (tex.IsEmpty()) return {};
      const PrimPath nodePath = path.AppendChild(name);
      MaterialNode& node = net.nodes[nodePath];
      node.nodeTypeId = type;
      node.parameters[in.file] = tex;
      node.parameters[in.uvindex] = texCoord;
      node.parameters[in.colorspace] = colorSpace.GetString();
      const tinygltf::Texture& t = model.textures[textureIndex];
      if (t.sampler >= 0 && std::size_t(t.sampler) < model.samplers.size()) {
        const tinygltf::Sampler& s = model.samplers[t.sampler];
        node.parameters[in.uaddressmode] = AddressMode(s.wrapS);
        node.parameters[in.vaddressmode] = AddressMode(s.wrapT);
        node.parameters[in.filtertype] =
            std::string(s.magFilter == TINYGLTF_TEXTURE_FILTER_NEAREST ? "closest" : "linear");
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

    // Base color: factor × texture (sRGB) × COLOR_0 (glTF §3.9.2).
    if (pbr.baseColorTexture.index >= 0) {
      const PrimPath tex = addTexture("base_color_texture", n.gltf_colorimage, pbr.baseColorTexture.index,
                                      pbr.baseColorTexture.texCoord, cs.srgb_texture,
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
    if (pbr.metallicRoughnessTexture.index >= 0) {
      const PrimPath tex = addTexture("metallic_roughness_texture", n.gltf_image_vector3, pbr.metallicRoughnessTexture.index,
                                      pbr.metallicRoughnessTexture.texCoord, cs.raw,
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

    // Normal map (raw), scale multiplies x and y (§3.9.3).
    if (m.normalTexture.index >= 0) {
      const PrimPath tex = addTexture("normal_texture", n.gltf_normalmap, m.normalTexture.index, m.normalTexture.texCoord,
                                      cs.raw, mptr + "/normalTexture");
      if (!tex.IsEmpty()) {
        net.nodes[tex].parameters[in.normal_scale] = float(m.normalTexture.scale);
        connect(net.nodes[surfacePath], in.normal, tex, in.out);
      }
    }
    // Occlusion (raw, R channel): 1 + strength * (texel - 1) = mix(1, texel, strength) (§3.9.4).
    if (m.occlusionTexture.index >= 0) {
      const PrimPath tex = addTexture("occlusion_texture", n.gltf_image_float, m.occlusionTexture.index,
                                      m.occlusionTexture.texCoord, cs.raw, mptr + "/occlusionTexture");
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
      const PrimPath tex = addTexture("emissive_texture", n.gltf_image_color3, m.emissiveTexture.index,
                                      m.emissiveTexture.texCoord, cs.srgb_texture, mptr + "/emissiveTexture");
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
