#include "hdgltf/schema/nodeRegistry.h"

#include <dlfcn.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <mutex>
#include <set>

#include <nlohmann/json.hpp>

namespace hdgltf {
namespace fs = std::filesystem;
using json = nlohmann::json;

namespace {
struct TypeName {
  NodeValueType type;
  const char* name;
};
constexpr TypeName kTypeNames[] = {
    {NodeValueType::Boolean, "boolean"},   {NodeValueType::Integer, "integer"},
    {NodeValueType::Float, "float"},       {NodeValueType::Vector2, "vector2"},
    {NodeValueType::Vector3, "vector3"},   {NodeValueType::Vector4, "vector4"},
    {NodeValueType::Color3, "color3"},     {NodeValueType::Color4, "color4"},
    {NodeValueType::Matrix33, "matrix33"}, {NodeValueType::String, "string"},
    {NodeValueType::Filename, "filename"}, {NodeValueType::Token, "token"},
    {NodeValueType::SurfaceShader, "surfaceshader"},
    {NodeValueType::DisplacementShader, "displacementshader"},
};

int Components(NodeValueType t) {
  switch (t) {
    case NodeValueType::Boolean:
    case NodeValueType::Integer:
    case NodeValueType::Float: return 1;
    case NodeValueType::Vector2: return 2;
    case NodeValueType::Vector3:
    case NodeValueType::Color3: return 3;
    case NodeValueType::Vector4:
    case NodeValueType::Color4: return 4;
    case NodeValueType::Matrix33: return 9;
    default: return 0;
  }
}

// Connections may join types of the same shape (color3 <-> vector3) as MaterialX's
// convert nodes would; everything else must match exactly.
bool ConnectionTypesCompatible(NodeValueType out, NodeValueType in) {
  if (out == in) return true;
  const bool outText = out == NodeValueType::String || out == NodeValueType::Filename || out == NodeValueType::Token;
  const bool inText = in == NodeValueType::String || in == NodeValueType::Filename || in == NodeValueType::Token;
  if (outText || inText) return outText && inText;
  if (out == NodeValueType::SurfaceShader || in == NodeValueType::SurfaceShader ||
      out == NodeValueType::DisplacementShader || in == NodeValueType::DisplacementShader) {
    return false;
  }
  return Components(out) == Components(in) && Components(in) > 1;
}

Expected<Value> JsonToValue(const json& j, NodeValueType t, const std::string& file, const std::string& ptr) {
  auto bad = [&]() -> Error {
    return MakeError(ErrorCode::TypeMismatch, std::string("default does not fit type ") + NodeValueTypeName(t), file, ptr);
  };
  auto floats = [&](std::size_t n, float* out) -> bool {
    if (!j.is_array() || j.size() != n) return false;
    for (std::size_t i = 0; i < n; ++i) {
      if (!j[i].is_number()) return false;
      out[i] = j[i].get<float>();
    }
    return true;
  };
  switch (t) {
    case NodeValueType::Boolean:
      if (!j.is_boolean()) return bad();
      return Value(j.get<bool>());
    case NodeValueType::Integer:
      if (!j.is_number_integer()) return bad();
      return Value(j.get<int>());
    case NodeValueType::Float:
      if (!j.is_number()) return bad();
      return Value(j.get<float>());
    case NodeValueType::Vector2: {
      glm::vec2 v;
      if (!floats(2, &v.x)) return bad();
      return Value(v);
    }
    case NodeValueType::Vector3:
    case NodeValueType::Color3: {
      glm::vec3 v;
      if (!floats(3, &v.x)) return bad();
      return Value(v);
    }
    case NodeValueType::Vector4:
    case NodeValueType::Color4: {
      glm::vec4 v;
      if (!floats(4, &v.x)) return bad();
      return Value(v);
    }
    case NodeValueType::Matrix33: {
      glm::mat3 m(1.0f);
      if (!floats(9, &m[0][0])) return bad();
      return Value(m);
    }
    case NodeValueType::String:
    case NodeValueType::Filename:
      if (!j.is_string()) return bad();
      return Value(j.get<std::string>());
    case NodeValueType::Token:
      if (!j.is_string()) return bad();
      return Value(Token(j.get<std::string>()));
    default:
      return bad();
  }
}

std::string ValueAsEnumString(const Value& v) {
  if (auto* s = ValueGet<std::string>(v)) return *s;
  if (auto* t = ValueGet<Token>(v)) return t->GetString();
  return {};
}
}  // namespace

const char* NodeValueTypeName(NodeValueType t) {
  for (const auto& tn : kTypeNames) {
    if (tn.type == t) return tn.name;
  }
  return "?";
}

std::optional<NodeValueType> ParseNodeValueType(const std::string& name) {
  for (const auto& tn : kTypeNames) {
    if (name == tn.name) return tn.type;
  }
  return std::nullopt;
}

bool ValueMatchesType(const Value& v, NodeValueType t) {
  switch (t) {
    case NodeValueType::Boolean: return ValueGet<bool>(v) != nullptr;
    case NodeValueType::Integer: return ValueGet<int>(v) != nullptr;
    case NodeValueType::Float: return ValueGet<float>(v) || ValueGet<double>(v) || ValueGet<int>(v);
    case NodeValueType::Vector2: return ValueGet<glm::vec2>(v) != nullptr;
    case NodeValueType::Vector3:
    case NodeValueType::Color3: return ValueGet<glm::vec3>(v) != nullptr;
    case NodeValueType::Vector4:
    case NodeValueType::Color4: return ValueGet<glm::vec4>(v) != nullptr;
    case NodeValueType::Matrix33: return ValueGet<glm::mat3>(v) != nullptr;
    case NodeValueType::String:
    case NodeValueType::Filename: return ValueGet<std::string>(v) || ValueGet<PrimPath>(v) || ValueGet<Token>(v);
    case NodeValueType::Token: return ValueGet<Token>(v) || ValueGet<std::string>(v);
    default: return false;
  }
}

const NodeInputDef* NodeDefinition::FindInput(const Token& name) const {
  for (const auto& i : inputs) {
    if (i.name == name) return &i;
  }
  return nullptr;
}

const NodeOutputDef* NodeDefinition::FindOutput(const Token& name) const {
  for (const auto& o : outputs) {
    if (o.name == name) return &o;
  }
  return nullptr;
}

Expected<void> NodeRegistry::LoadFile(const std::string& path) {
  std::ifstream file(path, std::ios::binary);
  if (!file) return MakeError(ErrorCode::FileNotFound, "cannot open node definition file", path);
  json doc = json::parse(file, nullptr, /*allow_exceptions=*/false);
  if (doc.is_discarded()) return MakeError(ErrorCode::InvalidJson, "not valid JSON", path);
  if (!doc.is_object() || !doc.contains("nodes") || !doc["nodes"].is_array()) {
    return MakeError(ErrorCode::InvalidJson, "expected an object with a \"nodes\" array", path, "/nodes");
  }
  std::vector<NodeDefinition> loaded;
  const json& nodes = doc["nodes"];
  for (std::size_t n = 0; n < nodes.size(); ++n) {
    const std::string nptr = "/nodes/" + std::to_string(n);
    const json& jn = nodes[n];
    if (!jn.is_object() || !jn.contains("id") || !jn["id"].is_string()) {
      return MakeError(ErrorCode::InvalidJson, "node needs a string \"id\"", path, nptr);
    }
    NodeDefinition def;
    def.id = Token(jn["id"].get<std::string>());
    def.context = Token(jn.value("context", std::string()));
    def.doc = jn.value("doc", std::string());
    if (jn.contains("mtlx") && jn["mtlx"].is_object()) {
      def.mtlxCategory = jn["mtlx"].value("category", std::string());
      def.mtlxType = jn["mtlx"].value("type", std::string());
    }
    def.sourceFile = path;
    for (const char* part : {"inputs", "outputs"}) {
      if (!jn.contains(part)) continue;
      const json& arr = jn[part];
      if (!arr.is_array()) return MakeError(ErrorCode::InvalidJson, std::string("\"") + part + "\" must be an array", path, nptr + "/" + part);
      for (std::size_t k = 0; k < arr.size(); ++k) {
        const std::string ptr = nptr + "/" + part + "/" + std::to_string(k);
        const json& ji = arr[k];
        if (!ji.is_object() || !ji.contains("name") || !ji["name"].is_string() || !ji.contains("type") ||
            !ji["type"].is_string()) {
          return MakeError(ErrorCode::InvalidJson, "needs string \"name\" and \"type\"", path, ptr);
        }
        auto type = ParseNodeValueType(ji["type"].get<std::string>());
        if (!type) return MakeError(ErrorCode::InvalidJson, "unknown type '" + ji["type"].get<std::string>() + "'", path, ptr + "/type");
        if (std::string(part) == "outputs") {
          def.outputs.push_back({Token(ji["name"].get<std::string>()), *type});
          continue;
        }
        NodeInputDef in;
        in.name = Token(ji["name"].get<std::string>());
        in.type = *type;
        if (ji.contains("default") && !ji["default"].is_null()) {
          auto v = JsonToValue(ji["default"], *type, path, ptr + "/default");
          if (!v) return v.error();
          in.defaultValue = *v;
        }
        if (ji.contains("min") && ji["min"].is_number()) in.minValue = ji["min"].get<double>();
        if (ji.contains("max") && ji["max"].is_number()) in.maxValue = ji["max"].get<double>();
        if (ji.contains("allowed")) {
          for (const auto& a : ji["allowed"]) {
            if (a.is_string()) in.allowedValues.push_back(a.get<std::string>());
          }
        }
        in.colorSpace = Token(ji.value("colorspace", std::string()));
        in.doc = ji.value("doc", std::string());
        def.inputs.push_back(std::move(in));
      }
    }
    if (def.outputs.empty()) return MakeError(ErrorCode::InvalidJson, "node has no outputs", path, nptr + "/outputs");
    loaded.push_back(std::move(def));
  }
  for (auto& def : loaded) {
    if (auto ok = Register(std::move(def)); !ok) {
      Error e = ok.error();
      e.file = path;
      return e;
    }
  }
  return {};
}

Expected<void> NodeRegistry::LoadDirectory(const std::string& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return MakeError(ErrorCode::FileNotFound, "node definition directory not found", dir);
  std::vector<std::string> files;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    if (e.path().extension() == ".json") files.push_back(e.path().string());
  }
  std::sort(files.begin(), files.end());
  if (files.empty()) return MakeError(ErrorCode::FileNotFound, "no *.json node definitions", dir);
  for (const auto& f : files) {
    if (auto ok = LoadFile(f); !ok) return ok;
  }
  return {};
}

Expected<void> NodeRegistry::Register(NodeDefinition def) {
  if (def.id.IsEmpty()) return MakeError(ErrorCode::InvalidValue, "node definition without id");
  if (_defs.count(def.id)) {
    return MakeError(ErrorCode::InvalidValue, "node type '" + def.id.GetString() + "' is defined twice");
  }
  _defs.emplace(def.id, std::move(def));
  return {};
}

const NodeDefinition* NodeRegistry::Find(const Token& id) const {
  auto it = _defs.find(id);
  return it == _defs.end() ? nullptr : &it->second;
}

std::vector<Token> NodeRegistry::GetNodeTypeIds() const {
  std::vector<Token> ids;
  for (const auto& [id, def] : _defs) ids.push_back(id);
  return ids;
}

std::vector<Error> NodeRegistry::Validate(const MaterialNetwork& net, const std::vector<Token>& requiredTerminals) const {
  std::vector<Error> errors;
  auto err = [&](ErrorCode code, const PrimPath& node, const std::string& input, const std::string& msg) {
    std::string where = "node " + node.GetString();
    if (!input.empty()) where += " input '" + input + "'";
    errors.push_back(MakeError(code, where + ": " + msg));
  };

  // Nodes, parameters and connections.
  for (const auto& [path, node] : net.nodes) {
    const NodeDefinition* def = Find(node.nodeTypeId);
    if (!def) {
      err(ErrorCode::UnknownNodeType, path, "", "unknown node type '" + node.nodeTypeId.GetString() + "'");
      continue;
    }
    for (const auto& [name, value] : node.parameters) {
      const NodeInputDef* in = def->FindInput(name);
      if (!in) {
        err(ErrorCode::UnknownInput, path, name.GetString(), "not an input of " + def->id.GetString());
        continue;
      }
      if (!ValueMatchesType(value, in->type)) {
        err(ErrorCode::TypeMismatch, path, name.GetString(),
            std::string("value of type ") + ValueTypeName(value) + " does not fit " + NodeValueTypeName(in->type));
        continue;
      }
      if (!in->allowedValues.empty() && (in->type == NodeValueType::String || in->type == NodeValueType::Token)) {
        const std::string s = ValueAsEnumString(value);
        if (std::find(in->allowedValues.begin(), in->allowedValues.end(), s) == in->allowedValues.end()) {
          err(ErrorCode::InvalidValue, path, name.GetString(), "'" + s + "' is not one of the allowed values");
        }
      }
    }
    for (const auto& [name, conns] : node.inputConnections) {
      const NodeInputDef* in = def->FindInput(name);
      if (!in) {
        err(ErrorCode::UnknownInput, path, name.GetString(), "connection to an input " + def->id.GetString() + " does not have");
        continue;
      }
      for (const auto& c : conns) {
        auto up = net.nodes.find(c.upstreamNode);
        if (up == net.nodes.end()) {
          err(ErrorCode::DanglingConnection, path, name.GetString(),
              "connected to missing node " + c.upstreamNode.GetString());
          continue;
        }
        const NodeDefinition* updef = Find(up->second.nodeTypeId);
        if (!updef) continue;  // reported as unknown node type
        const NodeOutputDef* out = updef->FindOutput(c.upstreamOutputName);
        if (!out) {
          err(ErrorCode::DanglingConnection, path, name.GetString(),
              "connected to missing output '" + c.upstreamOutputName.GetString() + "' of " + c.upstreamNode.GetString());
          continue;
        }
        if (!ConnectionTypesCompatible(out->type, in->type)) {
          err(ErrorCode::TypeMismatch, path, name.GetString(),
              std::string("output ") + c.upstreamNode.GetString() + "." + out->name.GetString() + " is " +
                  NodeValueTypeName(out->type) + ", input expects " + NodeValueTypeName(in->type));
        }
      }
    }
  }

  // Cycles: iterative DFS with colors over upstream edges.
  std::map<PrimPath, int> color;  // 0 white, 1 on stack, 2 done
  for (const auto& [start, unused] : net.nodes) {
    if (color[start] != 0) continue;
    std::vector<std::pair<PrimPath, std::vector<PrimPath>>> stack;
    auto upstreams = [&](const PrimPath& p) {
      std::vector<PrimPath> ups;
      auto it = net.nodes.find(p);
      if (it == net.nodes.end()) return ups;
      for (const auto& [in, conns] : it->second.inputConnections) {
        for (const auto& c : conns) {
          if (net.nodes.count(c.upstreamNode)) ups.push_back(c.upstreamNode);
        }
      }
      return ups;
    };
    color[start] = 1;
    stack.push_back({start, upstreams(start)});
    bool reported = false;
    while (!stack.empty()) {
      auto& [node, pending] = stack.back();
      if (pending.empty()) {
        color[node] = 2;
        stack.pop_back();
        continue;
      }
      PrimPath next = pending.back();
      pending.pop_back();
      if (color[next] == 1) {
        if (!reported) err(ErrorCode::Cycle, node, "", "is part of a cycle through " + next.GetString());
        reported = true;
      } else if (color[next] == 0) {
        color[next] = 1;
        stack.push_back({next, upstreams(next)});
      }
    }
  }

  // Terminals.
  for (const Token& t : requiredTerminals) {
    if (!net.terminals.count(t)) errors.push_back(MakeError(ErrorCode::MissingTerminal, "network has no '" + t.GetString() + "' terminal"));
  }
  for (const auto& [name, conn] : net.terminals) {
    auto it = net.nodes.find(conn.upstreamNode);
    if (it == net.nodes.end()) {
      errors.push_back(MakeError(ErrorCode::DanglingConnection,
                                 "terminal '" + name.GetString() + "' names missing node " + conn.upstreamNode.GetString()));
      continue;
    }
    const NodeDefinition* def = Find(it->second.nodeTypeId);
    if (def && !def->FindOutput(conn.upstreamOutputName)) {
      errors.push_back(MakeError(ErrorCode::DanglingConnection, "terminal '" + name.GetString() + "' names missing output '" +
                                                                    conn.upstreamOutputName.GetString() + "' of " +
                                                                    conn.upstreamNode.GetString()));
    }
  }
  return errors;
}

std::string NodeRegistry::GetBuiltinDirectory() {
  if (const char* env = std::getenv("HDGLTF_NODEDEFS"); env && *env) return env;
  // Installed layout: <libdir>/libhdgltf_schema.so -> <prefix>/share/hdgltf/nodedefs.
  Dl_info info{};
  if (dladdr(reinterpret_cast<void*>(&NodeRegistry::GetBuiltinDirectory), &info) && info.dli_fname) {
    fs::path installed = fs::path(info.dli_fname).parent_path() / HDGLTF_NODEDEFS_INSTALL_SUBDIR;
    std::error_code ec;
    if (fs::is_directory(installed, ec)) return fs::weakly_canonical(installed, ec).string();
  }
  return HDGLTF_NODEDEFS_BUILD_DIR;
}

namespace {
NodeRegistry* BuiltinRegistry();
}

const NodeRegistry& NodeRegistry::GetBuiltin() { return *BuiltinRegistry(); }

Expected<void> NodeRegistry::RegisterBuiltin(NodeDefinition def) {
  static std::mutex m;
  std::lock_guard lock(m);
  return BuiltinRegistry()->Register(std::move(def));
}

namespace {
NodeRegistry* BuiltinRegistry() {
  static NodeRegistry* reg = [] {
    auto* r = new NodeRegistry();
    if (auto ok = r->LoadDirectory(NodeRegistry::GetBuiltinDirectory()); !ok) {
      // The shipped definitions are part of the installation; without them nothing validates.
      std::fprintf(stderr, "hdgltf: %s\n", ok.error().ToString().c_str());
    }
    return r;
  }();
  return reg;
}
}  // namespace

}  // namespace hdgltf
