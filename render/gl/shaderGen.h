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

/// Texels per row of the instance cells' offset texture the vertex shader reads (cell c is
/// texel (c % width, c / width); glBatches.h).
inline constexpr int kCellTextureWidth = 4096;

/// Sampler state of a texture node (MaterialX address modes / filter type).
struct SamplerState {
  enum class Wrap { Periodic, Clamp, Mirror, Constant };
  Wrap wrapS = Wrap::Periodic, wrapT = Wrap::Periodic;
  bool nearest = false;     ///< magnification: closest texel
  bool minNearest = false;  ///< minification within a level: closest texel
  enum class Mip { None, Nearest, Linear } mip = Mip::Linear;
  bool operator==(const SamplerState& o) const {
    return wrapS == o.wrapS && wrapT == o.wrapT && nearest == o.nearest && minNearest == o.minNearest && mip == o.mip;
  }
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
    int uvSet = -1;            ///< TEXCOORD_n it is sampled with; -1: a computed coordinate
    double uvAreaScale = 1.0;  ///< area factor of its placement (|scale.x * scale.y|)
    double uvMinScale = 1.0;   ///< min(|scale.x|, |scale.y|) of its placement
    std::uint8_t channels = 0xF;  ///< bit c: the network reads channel c (R, G, B, A) of the lookup
  };
  std::vector<TextureSlot> textures;
  std::uint32_t texcoordSetsRead = 0;  ///< bit n: reads TEXCOORD_n
  bool readsVertexColor = false;
  bool usesNormalMap = false;         ///< a normal map is sampled (tangents matter)
  bool usesSheen = false;             ///< a sheen layer (KHR_materials_sheen): HD_SHEEN, the sheen table bound
  bool usesIridescence = false;       ///< a thin film (KHR_materials_iridescence): HD_IRIDESCENCE
  bool usesAnisotropy = false;        ///< an anisotropic lobe (KHR_materials_anisotropy): HD_ANISOTROPY, the tangent frame
  /// transmission (KHR_materials_transmission, _volume, _dispersion): HD_TRANSMISSION, and the
  /// render pass's capture of the opaque scene behind it (glTransmission.cpp)
  bool usesTransmission = false;
  /// with a thickness (KHR_materials_volume): the reference mode traces its draws' meshes (traceMesh.h)
  bool usesVolume = false;
  bool usesColor0 = false;             ///< COLOR_0 is read (gltf_pbr always multiplies it)
  int alphaMode = 0;                   ///< 0 OPAQUE, 1 MASK, 2 BLEND
  bool unlit = false;
  Token surfaceType;                   ///< node type of the surface terminal
  std::string libraries;               ///< GLSL of the surface models the network uses
  std::string surfaceCode;             ///< GLSL statements filling `SurfaceInputs s`
};

/// `textureAvailable(path)` says whether a texture bprim decoded; missing ones read their
/// node's `default` (glTF: an unusable texture must not break the material).
CompiledNetwork CompileNetwork(const MaterialNetwork& net, const NodeRegistry& registry,
                               const std::function<bool(const PrimPath&)>& textureAvailable);

/// How a primitive is rasterized (glTF modes: triangles, lines, points).
enum class PrimitiveKind { Triangles = 0, Lines = 1, Points = 2 };

/// Per-primitive features that change the program.
struct PrimFeatures {
  bool hasNormals = false;
  bool hasTangents = false;        ///< TANGENT (xyz + handedness w)
  std::uint32_t texcoordSets = 0;  ///< bit n: TEXCOORD_n present
  bool hasColor0 = false;
  bool doubleSided = false;
  PrimitiveKind kind = PrimitiveKind::Triangles;
  bool reference = false;          ///< the reference mode's program (Monte Carlo environment)
  bool perSample = false;          ///< shaded per MSAA sample: each sample takes its own share of the specular samples
  std::uint32_t Bits() const;
};

/// The features of `prim` the program actually uses with `net`: texcoord sets the network
/// reads, tangents only under a normal map, COLOR_0 only when the network reads it, culling
/// only for triangles. Everything else is neither uploaded nor part of the program key.
PrimFeatures EffectiveFeatures(const CompiledNetwork& net, const PrimFeatures& prim);

/// Small hashable feature key: programs are cached and shared by key. Built from the
/// network's structure signature and EffectiveFeatures(...).Bits().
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

ProgramKey MakeProgramKey(const CompiledNetwork& net, const PrimFeatures& prim);
/// Readable form of a key, e.g. "gltf_pbr#1a2b3c4d tri uv0 color0 tangents doubleSided".
std::string DescribeProgramKey(const CompiledNetwork& net, const PrimFeatures& prim);

/// A material model executed by the GL backend besides gltf_pbr (see docs/materials.md).
/// Its surface node must be defined in the node registry the delegate validates with.
/// `glsl` defines `void <function>(inout SurfaceInputs s, <inputs>)`, where <inputs> are the
/// node's inputs in definition order that have a GLSL type (bool, int, float, vec2-4, mat3);
/// string/filename/token inputs are not passed. The function fills `s` (base color, alpha,
/// metallic, roughness, normal, occlusion, emissive, ...) and is lit by the glTF BRDF, or sets
/// `s.unlit = true` / writes `s.color` with `s.customColor = true` to light it itself
/// (hdLightCount(), hdLightAt() and hdEnvironmentIrradiance() are available).
struct SurfaceModel {
  Token nodeType;
  std::string function;
  std::string glsl;
  Token alphaModeInput;  ///< optional integer input: 0 OPAQUE, 1 MASK, 2 BLEND
  Token alphaCutoffInput;
};
/// Registers (or replaces) a model process-wide; thread safe. Programs compiled afterwards use it.
void RegisterSurfaceModel(SurfaceModel model);
std::vector<Token> GetSurfaceModelTypes();  ///< gltf_pbr and every registered model

struct ShaderSources {
  std::string vertex;
  std::string fragment;
};
/// Complete GLSL 4.10 core sources for one (network, primitive) pair.
ShaderSources GenerateShaders(const CompiledNetwork& net, const PrimFeatures& prim);
/// The depth pre-pass's program, one for every (network, primitive) pair: of GenerateShaders'
/// vertex stage only its position (the same declarations and statements, gl_Position
/// invariant in both, so both programs rasterize the same depths), and an empty fragment
/// stage. For OPAQUE prims only: a MASK one's coverage needs its alpha.
ShaderSources GenerateDepthShaders();

/// The shared GLSL lighting library (SurfaceInputs, hdBrdf, hdShade, lights, environment);
/// it expects `#define HD_MAX_LIGHTS` first. Used by the BRDF stress test as-is.
const char* LightingGlsl();

/// Maximum punctual lights per draw (uniform arrays).
inline constexpr int kMaxLights = 8;

}  // namespace hdgltf::gl
