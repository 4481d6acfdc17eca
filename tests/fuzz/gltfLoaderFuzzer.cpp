// libFuzzer target over the glTF loader: any bytes, as .glb or .gltf, through Load (with
// the validation pass), Populate and every query a render delegate makes (topology,
// primvars, transforms, materials, texture decoding). Crashes, hangs, sanitizer reports and
// allocations beyond the RSS limit are failures. Built with clang (-DHDGLTF_FUZZ=ON);
// tests/fuzz/run_fuzzer.sh runs it.
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <memory>
#include <vector>

#include "gltfSceneDelegate.h"
#include "hdgltf/schema/nodeRegistry.h"
#include "hdgltf/schema/tokens.h"
#include "recordingDelegate.h"

using namespace hdgltf;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  SceneSource src;
  const bool binary = size >= 4 && std::memcmp(data, "glTF", 4) == 0;
  src.path = binary ? "fuzz.glb" : "fuzz.gltf";
  src.bytes = std::make_shared<std::vector<std::uint8_t>>(data, data + size);
  gltf::GltfSceneDelegate scene;
  SceneLoadOptions options;
  options.validate = true;  // the validation pass too (its rules read the data defensively)
  if (!scene.Load(src, options)) return 0;
  cli::RecordingRenderDelegate rd;
  RenderIndex index(rd);
  scene.Populate(index);
  const auto& pv = PrimvarTokens();
  std::size_t sink = 0;
  for (const PrimPath& id : index.GetRprimIds()) {
    const MeshTopology topo = scene.GetMeshTopology(id);
    const auto points = ValueGetOr(scene.Get(id, pv.points), ValueArray<glm::vec3>());
    if (topo.Validate(points.size())) sink += topo.Triangulate().size();
    sink += scene.GetBasisCurvesTopology(id).LineSegments(points.size()).size();
    for (const Token& k : {pv.normals, pv.tangents, pv.st0, pv.st1, pv.color0}) sink += scene.Get(id, k).index();
    sink += std::size_t(scene.GetTransform(id)[3][3] != 0.0) + scene.GetExtent(id).IsEmpty();
    const MaterialNetwork net = scene.GetMaterialResource(scene.GetMaterialId(id));
    sink += NodeRegistry::GetBuiltin().Validate(net).size();
  }
  for (const PrimPath& id : index.GetBprimIds(PrimTypeTokens().texture)) sink += scene.Get(id, TextureTokens().image).index();
  for (const PrimPath& id : index.GetSprimIds(PrimTypeTokens().camera)) sink += scene.GetCameraParamValue(id, CameraTokens().yfov).index();
  for (const PrimPath& id : index.GetSprimIds(PrimTypeTokens().light)) sink += scene.GetLightParamValue(id, LightTokens().range).index();
  return sink == std::size_t(-1) ? 1 : 0;
}
