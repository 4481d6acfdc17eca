#pragma once
// A small glTF 2.0 writer for the project's own test scenes and the embedded demo scene.
// It builds the JSON with nlohmann-json and one binary buffer; images are PNG-encoded with
// OpenImageIO. Not a general exporter: just enough to generate every test scene in code.
//   GltfWriter w;
//   int geo = w.AddGeometry(MakeUvSphere(32, 16, 1.0f));
//   int mat = w.AddMaterial({{"pbrMetallicRoughness", {{"metallicFactor", 0.0}}}});
//   int mesh = w.AddMesh(geo, mat);
//   w.AddRootNode({{"mesh", mesh}});
//   w.WriteGlb("scene.glb");
#include <cstdint>
#include <string>
#include <vector>

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>
#include <nlohmann/json.hpp>

namespace hdgltf::scenegen {

/// Triangle mesh data, right-handed, Y-up, counter-clockwise front faces, glTF UVs (0,0 top-left).
struct MeshData {
  std::vector<glm::vec3> positions;
  std::vector<glm::vec3> normals;     ///< may be empty
  std::vector<glm::vec2> uvs;         ///< may be empty
  std::vector<glm::vec4> colors;      ///< may be empty (COLOR_0)
  std::vector<glm::vec4> tangents;    ///< may be empty (TANGENT, w = handedness)
  std::vector<glm::vec2> uvs1;        ///< may be empty (TEXCOORD_1)
  std::vector<std::uint32_t> indices; ///< may be empty (non-indexed)
  int mode = 4;                       ///< glTF primitive mode (0 points, 1 lines, ..., 4 triangles)
};

MeshData MakeUvSphere(int segments, int rings, float radius);
/// Square in the XZ plane facing +Y, centered at the origin; UVs repeat `uvRepeat` times.
MeshData MakePlane(float size, float uvRepeat);
/// Axis-aligned cube with per-face normals and UVs.
MeshData MakeCube(float size);

/// Polygon meshes for subdivision tests and benchmarks (counts + indices, positions, UVs).
struct PolyMesh {
  std::vector<int> faceVertexCounts, faceVertexIndices;
  std::vector<glm::vec3> positions;
  std::vector<glm::vec2> uvs;  ///< per vertex
  std::vector<int> creaseIndices, creaseLengths;  ///< crease chains (vertex indices)
  std::vector<float> creaseWeights;               ///< one per chain
  std::vector<int> cornerIndices;
  std::vector<float> cornerWeights;
};
/// A cube of side `size` whose faces are n x n quads (shared vertices, closed).
PolyMesh MakeQuadCube(int n, float size);
/// The same cube with all 12 edges creased and the 8 corners sharp (sharpness 10).
PolyMesh MakeCreasedQuadCube(int n, float size);
/// A dome of quads around one vertex of valence `valence` (> 32 is high for OpenSubdiv).
PolyMesh MakeHighValenceDome(int valence, int rings);

/// 8-bit RGBA image, rows top to bottom.
struct Rgba8Image {
  int width = 0, height = 0;
  std::vector<std::uint8_t> pixels;
};
Rgba8Image MakeChecker(int size, int cells, glm::u8vec4 a, glm::u8vec4 b);
/// A GLB container from JSON text and a BIN chunk (omitted when empty), both padded to 4 bytes.
std::vector<std::uint8_t> MakeGlb(const std::string& json, std::vector<std::uint8_t> bin);

/// PNG bytes of the image (OpenImageIO, through a temporary file); empty on failure.
std::vector<std::uint8_t> EncodePng(const Rgba8Image& image);

class GltfWriter {
 public:
  GltfWriter();
  /// Stores the mesh's attributes once; several meshes may share a geometry.
  int AddGeometry(const MeshData& mesh);
  /// A mesh with one triangle primitive over `geometry`; material -1 = none (default material).
  int AddMesh(int geometry, int material, const std::string& name = {});
  int AddMaterial(const nlohmann::json& material);
  /// PNG image stored in the buffer (GLB) or beside the file (.gltf); returns the image index.
  int AddImage(const Rgba8Image& image, const std::string& name);
  /// Texture over an image with a sampler (glTF enums: 9729 LINEAR, 10497 REPEAT, ...).
  int AddTexture(int image, int magFilter = 9729, int minFilter = 9987, int wrapS = 10497, int wrapT = 10497);
  int AddCamera(const nlohmann::json& camera);
  /// KHR_lights_punctual light; adds the extension to extensionsUsed.
  int AddLight(const nlohmann::json& light);
  int AddNode(const nlohmann::json& node);  ///< not in the scene unless a root or a child
  int AddRootNode(const nlohmann::json& node);
  void AddChild(int parent, int child);
  nlohmann::json& Json() { return _json; }

  /// Binary glTF with everything embedded.
  std::vector<std::uint8_t> ToGlb() const;
  /// Writes `path` (.glb embedded, or .gltf with <stem>.bin and images beside it). False on I/O error.
  bool Write(const std::string& path) const;

 private:
  int AddBufferView(const void* data, std::size_t bytes, int target);
  int AddAccessor(int bufferView, int componentType, std::size_t count, const char* type,
                  const std::vector<float>& min = {}, const std::vector<float>& max = {});
  nlohmann::json _json;
  std::vector<std::uint8_t> _bin;
  struct ImageBlob {
    std::string name;
    std::vector<std::uint8_t> png;
    int bufferView;
  };
  std::vector<ImageBlob> _images;
  std::vector<nlohmann::json> _geometries;  // attribute/indices accessors per geometry
};

/// The embedded demo: a 5×5 grid of spheres (metallic 0→1 left to right, roughness 0→1
/// bottom to top) over a checker-textured ground plane, a camera and a directional light.
GltfWriter BuildDemoScene();
/// A textured quad facing the camera, for render tests: checker base color texture.
GltfWriter BuildTexturedQuadScene();
/// A transform hierarchy: a parent node rotated and translated with two children.
GltfWriter BuildHierarchyScene();
/// Three quads with a horizontal alpha ramp texture (alpha 0 -> 1) in front of a checker wall:
/// OPAQUE (left), MASK with alphaCutoff 0.5 (middle), BLEND (right).
GltfWriter BuildAlphaModesScene();
/// KHR_materials_variants: three quads, left red, middle blue, right red; variant "green"
/// makes the left and right ones green (a doubleSided material), "textured" makes the left
/// one checker-textured (the scene's only image) and the right one green; "unused" maps
/// nothing.
GltfWriter BuildMaterialVariantsScene();
/// KHR_materials_sheen: 2 x 4 spheres, sheen roughness 0.3 (top row) and 0.8; left to right a
/// dark blue base without sheen, the same base under a white sheen, under a pink sheen, and a
/// gold metal under a pale blue sheen.
GltfWriter BuildSheenScene();
/// KHR_materials_iridescence: a dark dielectric (top row) and a grey metal (bottom), roughness
/// 0.25, each without a film and with films of several IORs and thicknesses, a thickness
/// texture (G) and a strength texture (R).
GltfWriter BuildIridescenceScene();
/// KHR_materials_anisotropy: grey metals (roughness 0.3) without anisotropy, at strength 0.5
/// and 1, rotated 90 degrees (top row); through a direction checker (+x / +y) and a strength
/// checker (1 / 0), a dark red dielectric, and a metal whose TANGENT runs along the meridians.
GltfWriter BuildAnisotropyScene();
/// KHR_materials_transmission, _volume and _dispersion: 2 x 4 smooth white dielectric spheres
/// (radius 0.45) in front of an unlit orange / blue checker 1.5 behind them. Top row thin-walled:
/// opaque, clear (transmission 1), rough 0.4, a transmission checker (R 1 / 0); bottom row: a
/// green-tinted base color, a volume (thickness 0.9) attenuated toward red over 0.5, a thickness
/// checker (G 1 / 0.2) attenuated toward blue, and a volume with dispersion 5.
GltfWriter BuildTransmissionScene();
/// One sphere per material extension (2 x 6, radius 0.42) in front of an unlit grey checker,
/// under one directional light: clearcoat, specular (an orange F0), ior 2.4, sheen,
/// iridescence, anisotropy (top row); transmission, volume (attenuated toward blue),
/// dispersion, pbrSpecularGlossiness (a gold F0), emissive_strength 1.5, unlit, whose primitive
/// maps KHR_materials_variants' variant "red" (bottom row).
GltfWriter BuildExtensionSheetScene();
/// KHR_materials_pbrSpecularGlossiness (required): 2 x 4 spheres; top row factors only
/// (plastic, gold, a tinted specular, a rough grey), bottom row textured (a diffuse checker,
/// a specular-glossiness checker, both, both under factors).
GltfWriter BuildSpecularGlossinessScene();
/// Two quads seen from behind: single-sided (culled, invisible) left, doubleSided right
/// (drawn, lit with the reversed normal).
GltfWriter BuildDoubleSidedScene();
/// A gray ground plane and spheres lit only by a point light (with range) and a spot light.
GltfWriter BuildPunctualLightsScene();
/// A checker-textured cube authored as triangle pairs, with extras.subdivision asking for
/// Catmull-Clark at `level` (quads recovered from faceVertexCounts) and the top face's
/// edges creased (sharpness 10), beside an uncreased copy.
GltfWriter BuildSubdivisionScene(int level, bool adaptive = false);

/// The fidelity sphere grid: 5 x 5 spheres, metallic 0 -> 1 left to right and roughness
/// 0 -> 1 bottom to top, base color (0.9, 0.9, 0.9); no lights, no ground, no camera (the
/// renderer frames it), so image-based lighting alone shades it.
GltfWriter BuildSphereGridScene();

/// The material test sheet (docs/materials.md): a 4 x 4 grid of spheres, one glTF material
/// feature each (row by row from the top left): default material, base color texture,
/// metallic gold, metallicRoughness texture; normal map, occlusion, emissive x strength,
/// COLOR_0; MASK, BLEND, unlit, KHR_texture_transform; KHR_materials_ior 2.4,
/// KHR_materials_specular 0, specular color, KHR_materials_clearcoat.
GltfWriter BuildMaterialSheetScene();

/// The loader benchmark's large scene: `meshes` UV spheres of segments x (segments + 1) rings
/// (2 * segments^2 triangles each; the defaults give 1,024,000 triangles), every one its own
/// geometry, `materials` materials over `textures` distinct 512 x 512 PNG base color textures.
GltfWriter BuildLargeScene(int meshes = 500, int materials = 100, int textures = 50, int segments = 32);

}  // namespace hdgltf::scenegen
