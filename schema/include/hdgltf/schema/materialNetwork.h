#pragma once
// MaterialNetwork: the shape of Hydra's HdMaterialNetwork2. Nodes keyed by path, each with a
// node type id (a NodeRegistry definition), parameter values and input connections;
// terminals ("surface", "displacement") name the node outputs the renderer consumes.
//   MaterialNetwork net;
//   auto& pbr = net.nodes[mat.AppendChild("pbr")];  pbr.nodeTypeId = Token("gltf_pbr");
//   pbr.parameters[Token("metallic")] = 0.0f;
//   net.terminals[Token("surface")] = {mat.AppendChild("pbr"), Token("out")};
#include <map>
#include <vector>

#include "hdgltf/schema/primPath.h"
#include "hdgltf/schema/value.h"

namespace hdgltf {

struct MaterialConnection {
  PrimPath upstreamNode;
  Token upstreamOutputName;
  bool operator==(const MaterialConnection& o) const {
    return upstreamNode == o.upstreamNode && upstreamOutputName == o.upstreamOutputName;
  }
};

struct MaterialNode {
  Token nodeTypeId;
  std::map<Token, Value> parameters;
  std::map<Token, std::vector<MaterialConnection>> inputConnections;
};

struct MaterialNetwork {
  std::map<PrimPath, MaterialNode> nodes;
  std::map<Token, MaterialConnection> terminals;
  std::vector<Token> primvars;  ///< primvar names the network reads (texcoords, colors)
};

}  // namespace hdgltf
