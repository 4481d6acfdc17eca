#pragma once
// A reader for the subset of USD ASCII that `hdgltf convert` writes (prims, typed attributes
// with scalar/tuple/array values, connections, relationships, metadata blocks), so tests can
// re-read and check converted scenes without USD itself (not packaged in Debian 12).
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace hdgltf::test {

struct UsdaValue {
  std::vector<double> numbers;       ///< every number, flattened (tuples and arrays)
  std::vector<std::string> strings;  ///< quoted strings and tokens
  std::vector<std::string> paths;    ///< <...> targets
  std::vector<std::string> assets;   ///< @...@ asset paths
  int tupleSize = 0;                 ///< components per element of an array of tuples (0: scalars)
  std::size_t elements = 0;          ///< array length (1 for a single value)
};

struct UsdaAttribute {
  std::string type;  ///< "point3f[]", "rel", ...
  std::string name;  ///< "points", "inputs:st.connect", "material:binding"
  bool uniform = false;
  bool hasValue = false;
  UsdaValue value;
  std::map<std::string, UsdaValue> metadata;  ///< e.g. interpolation
};

struct UsdaPrim {
  std::string type;  ///< "Mesh", "Xform", "Material", "Shader", ...
  std::string name;
  std::string path;  ///< "/Root/Scene/node"
  std::vector<UsdaAttribute> attributes;
  std::vector<std::unique_ptr<UsdaPrim>> children;
  std::map<std::string, UsdaValue> metadata;  ///< e.g. apiSchemas
  const UsdaAttribute* Find(const std::string& name) const;
};

struct UsdaStage {
  std::map<std::string, UsdaValue> metadata;  ///< defaultPrim, upAxis, ...
  std::vector<std::unique_ptr<UsdaPrim>> roots;
  std::map<std::string, const UsdaPrim*> byPath;
};

/// Parses `text`; on failure returns null and sets `error` (line number and what was expected).
std::unique_ptr<UsdaStage> ParseUsda(const std::string& text, std::string& error);

}  // namespace hdgltf::test
