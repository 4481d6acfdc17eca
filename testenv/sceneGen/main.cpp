// hdgltf_scenegen: writes the project's generated test scenes.
// Usage: hdgltf_scenegen (demo|quad|hierarchy|subdiv|materials|spheres|alpha|large) OUT.(glb|gltf)
#include <cstdio>
#include <functional>
#include <map>
#include <string>

#include "gltfWriter.h"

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
      {"large", [] { return BuildLargeScene(); }}};
  auto it = argc == 3 ? scenes.find(argv[1]) : scenes.end();
  if (it == scenes.end()) {
    std::fprintf(stderr, "usage: hdgltf_scenegen (demo|quad|hierarchy|subdiv|materials|spheres|alpha|large) OUT.(glb|gltf)\n");
    return 2;
  }
  if (!it->second().Write(argv[2])) {
    std::fprintf(stderr, "hdgltf_scenegen: %s: cannot write\n", argv[2]);
    return 1;
  }
  return 0;
}
