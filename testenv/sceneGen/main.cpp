// hdgltf_scenegen: writes the project's generated test scenes.
// Usage: hdgltf_scenegen (demo|quad|hierarchy|subdiv|materials|spheres|alpha|variants|sheen|iridescence|anisotropy|transmission|extensions|specgloss|large) OUT.(glb|gltf)
//        hdgltf_scenegen (flat|chain|tree) NODES OUT.gltf [MESHES [MATERIALS]]
//                                                   (scaleScene.h: large-scene benchmarks)
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <map>
#include <string>

#include "gltfWriter.h"
#include "scaleScene.h"

int main(int argc, char** argv) {
  using namespace hdgltf::scenegen;
  const std::map<std::string, std::function<GltfWriter()>> scenes = {
      {"demo", BuildDemoScene},
      {"quad", BuildTexturedQuadScene},
      {"hierarchy", BuildHierarchyScene},
      {"subdiv", [] { return BuildSubdivisionScene(2); }},
      {"materials", BuildMaterialSheetScene},
      {"spheres", BuildSphereGridScene},
      {"alpha", BuildAlphaModesScene},
      {"variants", BuildMaterialVariantsScene},
      {"sheen", BuildSheenScene},
      {"iridescence", BuildIridescenceScene},
      {"anisotropy", BuildAnisotropyScene},
      {"transmission", BuildTransmissionScene},
      {"extensions", BuildExtensionSheetScene},
      {"specgloss", BuildSpecularGlossinessScene},
      {"large", [] { return BuildLargeScene(); }}};
  ScaleSceneSpec spec;
  if (argc >= 4 && argc <= 6 && ParseHierarchy(argv[1], spec.hierarchy)) {
    spec.nodes = std::atoll(argv[2]);
    if (argc >= 5) spec.meshes = std::atoi(argv[4]);
    if (argc >= 6) spec.materials = std::atoi(argv[5]);
    if (spec.meshes < 1 || spec.materials < 1) {
      std::fprintf(stderr, "hdgltf_scenegen: MESHES and MATERIALS must be >= 1\n");
      return 2;
    }
    if (spec.nodes < 1 || !WriteScaleScene(spec, argv[3])) {
      std::fprintf(stderr, "hdgltf_scenegen: %s: cannot write (NODES must be >= 1)\n", argv[3]);
      return 1;
    }
    return 0;
  }
  auto it = argc == 3 ? scenes.find(argv[1]) : scenes.end();
  if (it == scenes.end()) {
    std::fprintf(stderr, "usage: hdgltf_scenegen (demo|quad|hierarchy|subdiv|materials|spheres|alpha|variants|sheen|iridescence|anisotropy|transmission|extensions|specgloss|large) OUT.(glb|gltf)\n"
                         "       hdgltf_scenegen (flat|chain|tree) NODES OUT.gltf [MESHES [MATERIALS]]\n");
    return 2;
  }
  if (!it->second().Write(argv[2])) {
    std::fprintf(stderr, "hdgltf_scenegen: %s: cannot write\n", argv[2]);
    return 1;
  }
  return 0;
}
