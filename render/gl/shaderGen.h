#pragma once
// Material network -> GLSL. Any valid DAG of the supported nodes (any depth) compiles into
// one fragment-shader function; only features the network and the primitive need are
// emitted (texture slots, UV sets, vertex color, normal mapping, alpha test, lighting).
// Unconnected inputs become uniforms, so editing a value never recompiles; inputs that
// change the code (alpha_mode, unlit, uvindex, extract index, texture presence) are part of
// the structure signature. Pure CPU code: no GL calls (tests run it without a context).
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "hdgltf/schema/materialNetwork.h"
#include "hdgltf/schema/nodeRegistry.h"

namespace hdgltf::gl {

/// Sampler state of a texture node (MaterialX address modes / filter type).
struct SamplerState {
  enum class Wrap { Periodic, Clamp, Mirror, Constant };
  Wrap wrapS = Wrap::Periodic, wrapT = Wrap::Periodic;
  bool nearest = false;
  bool operator==(const SamplerState& o) const { return wrapS == o.wrapS && wrapT == o.wrapT && nearest == o.nearest; }
};

/// A compiled network: GLSL for the surface inputs plus what the draw must bind.
struct CompiledNetwork {
  bool valid = false;
  std::vector<std::string> errors;   ///< why it is invalid (each names node and input)
  std::string signature;             ///< structure only (no values): equal -> same code
  std::uint64_t structureHash = 0;   ///< FNV-1a of signature
  struct Uniform {
    std::string glslName;
    NodeValueType type;
    Value value;
    PrimPath node;
    Token input;
  };
  std::vector<Uniform> uniforms;
  struct TextureSlot {
    std::string glslName;
    PrimPath texture;
    SamplerState sampler;
  };
  std::vector<TextureSlot> textures;
  std::uint32_t texcoordSetsRead = 0;  ///< bit n: reads TEXCOORD_n
  bool readsVertexColor = false;
  bool usesNormalMap = false;
  int alphaMode = 0;                   ///< 0 OPAQUE, 1 MASK, 2 BLEND
  bool unlit = false;
  std::string surfaceCode;             ///< GLSL statements filling `SurfaceInputs s`
};

/// `textureAvailable(path)` says whether a texture bprim decoded; missing ones read their
/// node's `default` (glTF: an unusable texture must not break the material).
CompiledNetwork CompileNetwork(const MaterialNetwork& net, const NodeRegistry& registry,
                               const std::function<bool(const PrimPath&)>& textureAvailable);

/// Per-primitive features that change the program.
struct PrimFeatures {
  bool hasNormals = false;
  std::uint32_t texcoordSets = 0;  ///< bit n: TEXCOORD_n present
  bool hasColor0 = false;
  bool doubleSided = false;
  std::uint32_t Bits() const;
};

/// Small hashable key: programs are cached and shared by key.
struct ProgramKey {
  std::uint64_t structureHash = 0;
  std::uint32_t primBits = 0;
  bool operator==(const ProgramKey& o) const { return structureHash == o.structureHash && primBits == o.primBits; }
};
struct ProgramKeyHash {
  std::size_t operator()(const ProgramKey& k) const { return std::size_t(k.structureHash ^ (std::uint64_t(k.primBits) * 0x9E3779B97F4A7C15ull)); }
};

/// Which TEXCOORD sets a program reads: what the network reads that the prim has.
std::uint32_t UsedTexcoordSets(const CompiledNetwork& net, const PrimFeatures& prim);

struct ShaderSources {
  std::string vertex;
  std::string fragment;
};
/// Complete GLSL 4.10 core sources for one (network, primitive) pair.
ShaderSources GenerateShaders(const CompiledNetwork& net, const PrimFeatures& prim);

/// Maximum punctual lights per draw (uniform arrays).
inline constexpr int kMaxLights = 8;

}  // namespace hdgltf::gl
