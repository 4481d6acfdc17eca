#pragma once
// NodeRegistry: material node definitions loaded from JSON files (schema/nodedefs/*.json),
// and validation of MaterialNetworks against them.
// JSON format of one file: {"nodes":[{"id":"gltf_pbr","context":"surface","doc":"...",
//   "inputs":[{"name":"metallic","type":"float","default":1.0,"min":0,"max":1,
//              "allowed":["OPAQUE",...], "colorspace":"srgb_texture", "uniform":true}],
//   "outputs":[{"name":"out","type":"surfaceshader"}]}]}
// Thread safety: loading is not thread safe; Find/Validate are safe once loading is done.
//   NodeRegistry reg; if (auto ok = reg.LoadDirectory(dir); !ok) ...;
//   std::vector<Error> errs = reg.Validate(network);
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "hdgltf/schema/materialNetwork.h"
#include "hdgltf/schema/result.h"

namespace hdgltf {

/// Value types of node inputs and outputs, named as in MaterialX.
enum class NodeValueType {
  Boolean, Integer, Float, Vector2, Vector3, Vector4, Color3, Color4, Matrix33,
  String, Filename, Token, SurfaceShader, DisplacementShader
};
HDGLTF_API const char* NodeValueTypeName(NodeValueType t);
HDGLTF_API std::optional<NodeValueType> ParseNodeValueType(const std::string& name);
/// True if `v` can be a parameter of type `t` (int for Float is accepted; strings for tokens).
HDGLTF_API bool ValueMatchesType(const Value& v, NodeValueType t);

struct NodeInputDef {
  Token name;
  NodeValueType type = NodeValueType::Float;
  Value defaultValue;
  std::optional<double> minValue, maxValue;
  std::vector<std::string> allowedValues;  ///< for enumerated string/integer inputs
  Token colorSpace;  ///< hint for image inputs: "srgb_texture", "raw", or empty
  std::string doc;
};

struct NodeOutputDef {
  Token name;
  NodeValueType type = NodeValueType::Float;
};

struct HDGLTF_API NodeDefinition {
  Token id;
  Token context;  ///< "surface", "texture", "geometry", "math"
  std::string doc;
  std::vector<NodeInputDef> inputs;
  std::vector<NodeOutputDef> outputs;
  std::string sourceFile;
  std::string mtlxCategory;  ///< MaterialX node category ("gltf_image"); empty: not a MaterialX node
  std::string mtlxType;      ///< MaterialX output type ("color3", "multioutput", ...)
  const NodeInputDef* FindInput(const Token& name) const;
  const NodeOutputDef* FindOutput(const Token& name) const;
};

class HDGLTF_API NodeRegistry {
 public:
  /// Loads one JSON definition file. Errors name the file and the JSON pointer.
  Expected<void> LoadFile(const std::string& path);
  /// Loads every *.json in `dir` (sorted by name).
  Expected<void> LoadDirectory(const std::string& dir);
  /// Adds a definition built in code (for plugins registering a new material model).
  Expected<void> Register(NodeDefinition def);

  const NodeDefinition* Find(const Token& id) const;
  std::vector<Token> GetNodeTypeIds() const;

  /// Checks every node, parameter, connection and terminal. `requiredTerminals` must each be
  /// present. Returns every problem found (empty = valid); each names node and input.
  std::vector<Error> Validate(const MaterialNetwork& net,
                              const std::vector<Token>& requiredTerminals = {Token("surface")}) const;

  /// The registry of the definitions shipped with hdgltf (loaded once, from the directory
  /// compiled in at build time or from $HDGLTF_NODEDEFS when set). Thread safe.
  static const NodeRegistry& GetBuiltin();
  /// Adds a definition to the builtin registry (a plugin's material model). Call it at
  /// startup, before scenes are loaded or rendered: it is not safe against concurrent Find.
  static Expected<void> RegisterBuiltin(NodeDefinition def);
  /// Where the shipped node definitions are looked up.
  static std::string GetBuiltinDirectory();

 private:
  std::map<Token, NodeDefinition> _defs;
};

}  // namespace hdgltf
