#include "programKeys.h"

#include <set>

#include "hdgltf/schema/tokens.h"

namespace hdgltf::gl {

PrimFeatures FeaturesFromScene(SceneDelegate& scene, const RenderIndex& index, const PrimPath& rprim) {
  const auto& pv = PrimvarTokens();
  const auto& types = PrimTypeTokens();
  PrimFeatures f;
  const Token type = index.GetRprimType(rprim);
  f.kind = type == types.points ? PrimitiveKind::Points : type == types.basisCurves ? PrimitiveKind::Lines : PrimitiveKind::Triangles;
  const Token sets[4] = {pv.st0, pv.st1, pv.st2, pv.st3};
  for (const PrimvarDescriptor& d : scene.GetPrimvarDescriptors(rprim, Interpolation::Vertex)) {
    if (d.name == pv.normals) f.hasNormals = true;
    if (d.name == pv.tangents) f.hasTangents = true;
    if (d.name == pv.color0) f.hasColor0 = true;
    for (int s = 0; s < 4; ++s) {
      if (d.name == sets[s]) f.texcoordSets |= 1u << s;
    }
  }
  // Subdivided meshes gain normals from the limit surface.
  if (f.kind == PrimitiveKind::Triangles && scene.GetMeshTopology(rprim).scheme != SubdivisionScheme::None &&
      scene.GetDisplayStyle(rprim).refineLevel > 0) {
    f.hasNormals = true;
  }
  f.doubleSided = scene.GetDoubleSided(rprim);
  return f;
}

SceneProgramKeys CollectProgramKeys(SceneDelegate& scene, const RenderIndex& index, const NodeRegistry& registry) {
  SceneProgramKeys out;
  std::set<PrimPath> textures;
  for (const PrimPath& t : index.GetBprimIds(PrimTypeTokens().texture)) textures.insert(t);
  auto available = [&](const PrimPath& p) { return textures.count(p) > 0; };
  std::map<PrimPath, CompiledNetwork> compiled;
  CompiledNetwork fallback;
  {
    MaterialNetwork net;
    const PrimPath s = PrimPath::AbsoluteRoot().AppendChild("FallbackMaterial").AppendChild("surface");
    net.nodes[s].nodeTypeId = NodeTypeTokens().gltf_pbr;
    net.terminals[MaterialTerminalTokens().surface] = {s, NodeInputTokens().out};
    fallback = CompileNetwork(net, registry, available);
  }
  for (const PrimPath& id : index.GetRprimIds()) {
    if (!scene.GetVisible(id)) continue;
    const PrimPath material = scene.GetMaterialId(id);
    auto it = compiled.find(material);
    if (it == compiled.end()) {
      it = compiled.emplace(material, CompileNetwork(scene.GetMaterialResource(material), registry, available)).first;
    }
    const CompiledNetwork* net = &it->second;
    if (!net->valid) {
      ++out.invalidMaterials;
      net = &fallback;
    }
    const PrimFeatures f = FeaturesFromScene(scene, index, id);
    const ProgramKey key = MakeProgramKey(*net, f);
    auto& entry = out.keys[{key.structureHash, key.primBits}];
    if (entry.first.empty()) entry.first = DescribeProgramKey(*net, f);
    ++entry.second;
  }
  return out;
}

}  // namespace hdgltf::gl
