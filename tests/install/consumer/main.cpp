// Uses the installed core library: tokens, paths, node registry and plugin discovery.
#include <cstdio>

#include "hdgltf/schema/nodeRegistry.h"
#include "hdgltf/schema/pluginRegistry.h"
#include "hdgltf/schema/tokens.h"

int main() {
  using namespace hdgltf;
  const PrimPath p = PrimPath::Parse("/World/mesh0").value();
  if (p.GetParent().GetString() != "/World") return 1;
  if (!NodeRegistry::GetBuiltin().Find(NodeTypeTokens().gltf_pbr)) return 2;  // installed nodedefs
  PluginRegistry& reg = PluginRegistry::GetInstance();                        // installed plugins
  if (!reg.FindSceneDelegateForExtension("glb")) return 3;
  if (!reg.FindRenderDelegate()) return 4;
  std::printf("consumer ok: %zu plugin types\n", reg.GetAllTypes().size());
  return 0;
}
