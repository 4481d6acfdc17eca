// hdgltf_scenegen: writes the project's generated test scenes.
// Usage: hdgltf_scenegen (demo|quad|hierarchy|subdiv|materials|large) OUT.(glb|gltf)
#include <cstdio>
#include <string>

#include "gltfWriter.h"

int main(int argc, char** argv) {
  using namespace hdgltf::scenegen;
  if (argc != 3) {
    std::fprintf(stderr, "usage: hdgltf_scenegen (demo|quad|hierarchy|subdiv|materials|large) OUT.(glb|gltf)\n");
    return 2;
  }
  const std::string which = argv[1];
  GltfWriter w = which == "demo" ? BuildDemoScene()
                 : which == "quad" ? BuildTexturedQuadScene()
                 : which == "hierarchy" ? BuildHierarchyScene()
                 : which == "subdiv" ? BuildSubdivisionScene(2)
                 : which == "materials" ? BuildMaterialSheetScene()
                 : which == "large" ? BuildLargeScene() : GltfWriter();
  if (which != "demo" && which != "quad" && which != "hierarchy" && which != "subdiv" && which != "materials" && which != "large") {
    std::fprintf(stderr, "hdgltf_scenegen: unknown scene '%s'\n", which.c_str());
    return 2;
  }
  if (!w.Write(argv[2])) {
    std::fprintf(stderr, "hdgltf_scenegen: %s: cannot write\n", argv[2]);
    return 1;
  }
  return 0;
}
