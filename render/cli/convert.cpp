#include "convert.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <optional>
#include <set>
#include <sstream>

#include <glm/gtc/matrix_inverse.hpp>
#include <nlohmann/json.hpp>

#include "hdgltf/schema/nodeRegistry.h"
#include "hdgltf/schema/pluginRegistry.h"
#include "hdgltf/schema/tokens.h"
#include "atomicFile.h"
#include "batch.h"
#include "convertText.h"
#include "usdaWriter.h"
#include "recordingDelegate.h"

namespace hdgltf::cli {
namespace fs = std::filesystem;
using json = nlohmann::json;

namespace {

// --- MaterialX ------------------------------------------------------------------------------

std::string MtlxValue(const Value& v) {
  if (auto* s = ValueGet<std::string>(v)) return *s;
  if (auto* t = ValueGet<Token>(v)) return t->GetString();
  if (auto* b = ValueGet<bool>(v)) return *b ? "true" : "false";
  if (auto* i = ValueGet<int>(v)) return std::to_string(*i);
  if (auto* f = ValueGet<float>(v)) return Num(*f);
  if (auto* d = ValueGet<double>(v)) return Num(*d);
  auto join = [](const float* p, int n) {
    std::string s;
    for (int i = 0; i < n; ++i) s += (i ? ", " : "") + Num(p[i]);
    return s;
  };
  if (auto* v2 = ValueGet<glm::vec2>(v)) return join(&v2->x, 2);
  if (auto* v3 = ValueGet<glm::vec3>(v)) return join(&v3->x, 3);
  if (auto* v4 = ValueGet<glm::vec4>(v)) return join(&v4->x, 4);
  return {};
}
std::string XmlEscape(const std::string& s) {
  std::string o;
  for (char c : s) {
    switch (c) {
      case '&': o += "&amp;"; break;
      case '<': o += "&lt;"; break;
      case '>': o += "&gt;"; break;
      case '"': o += "&quot;"; break;
      default: o += c;
    }
  }
  return o;
}
std::string MtlxName(const PrimPath& material, const PrimPath& node) { return material.GetName().GetString() + "_" + node.GetName().GetString(); }

std::string WriteMtlx(SceneDelegate& scene, const RenderIndex& index, TextureFiles& files, ConversionReport& report) {
  const NodeRegistry& reg = NodeRegistry::GetBuiltin();
  std::ostringstream o;
  o << "<?xml version=\"1.0\"?>\n<materialx version=\"1.38\" colorspace=\"lin_rec709\">\n";
  for (const PrimPath& id : index.GetSprimIds(PrimTypeTokens().material)) {
    const MaterialNetwork net = scene.GetMaterialResource(id);
    std::string surfaceName;
    for (const auto& [path, node] : net.nodes) {
      const NodeDefinition* def = reg.Find(node.nodeTypeId);
      if (!def || def->mtlxCategory.empty()) {
        report.warnings.push_back(id.GetString() + ": node " + path.GetName().GetString() + " (" + node.nodeTypeId.GetString() +
                                  ") has no MaterialX equivalent; dropped");
        continue;
      }
      const std::string name = MtlxName(id, path);
      o << "  <" << def->mtlxCategory << " name=\"" << XmlEscape(name) << "\" type=\"" << def->mtlxType << "\">\n";
      for (const NodeInputDef& in : def->inputs) {
        const std::string type = NodeValueTypeName(in.type);
        if (auto c = node.inputConnections.find(in.name); c != node.inputConnections.end() && !c->second.empty()) {
          const MaterialConnection& conn = c->second.front();
          const MaterialNode* up = net.nodes.count(conn.upstreamNode) ? &net.nodes.at(conn.upstreamNode) : nullptr;
          const NodeDefinition* upDef = up ? reg.Find(up->nodeTypeId) : nullptr;
          o << "    <input name=\"" << in.name.GetString() << "\" type=\"" << type << "\" nodename=\""
            << XmlEscape(MtlxName(id, conn.upstreamNode)) << "\"";
          if (upDef && upDef->outputs.size() > 1) o << " output=\"" << conn.upstreamOutputName.GetString() << "\"";
          o << " />\n";
          continue;
        }
        auto p = node.parameters.find(in.name);
        if (p == node.parameters.end()) continue;
        std::string value;
        std::string extra;
        if (in.name == NodeInputTokens().file) {
          if (auto* tex = ValueGet<PrimPath>(p->second)) {
            value = files.FileFor(*tex);
            const std::string cs = ValueGetOr(node.parameters.count(NodeInputTokens().colorspace)
                                                  ? node.parameters.at(NodeInputTokens().colorspace) : Value(), std::string("srgb_texture"));
            extra = " colorspace=\"" + cs + "\"";
          }
        } else if (in.type == NodeValueType::Integer && !in.allowedValues.empty() && in.name == NodeInputTokens().alpha_mode) {
          value = std::to_string(int(AsDouble(p->second, 0)));
        } else {
          value = MtlxValue(p->second);
        }
        if (value.empty() && in.type != NodeValueType::String && in.type != NodeValueType::Filename) continue;
        o << "    <input name=\"" << in.name.GetString() << "\" type=\"" << type << "\" value=\"" << XmlEscape(value) << "\"" << extra << " />\n";
      }
      o << "  </" << def->mtlxCategory << ">\n";
      if (def->context == Token("surface")) surfaceName = name;
    }
    if (!surfaceName.empty()) {
      o << "  <surfacematerial name=\"" << XmlEscape(id.GetName().GetString()) << "\" type=\"material\">\n"
        << "    <input name=\"surfaceshader\" type=\"surfaceshader\" nodename=\"" << XmlEscape(surfaceName) << "\" />\n"
        << "  </surfacematerial>\n";
    }
  }
  o << "</materialx>\n";
  return o.str();
}

// --- JSON dump ------------------------------------------------------------------------------

json ValueJson(const Value& v) {
  if (auto* s = ValueGet<std::string>(v)) return *s;
  if (auto* t = ValueGet<Token>(v)) return t->GetString();
  if (auto* p = ValueGet<PrimPath>(v)) return p->GetString();
  if (auto* b = ValueGet<bool>(v)) return *b;
  if (auto* i = ValueGet<int>(v)) return *i;
  if (auto* f = ValueGet<float>(v)) return *f;
  if (auto* d = ValueGet<double>(v)) return *d;
  if (auto* v2 = ValueGet<glm::vec2>(v)) return json{v2->x, v2->y};
  if (auto* v3 = ValueGet<glm::vec3>(v)) return json{v3->x, v3->y, v3->z};
  if (auto* v4 = ValueGet<glm::vec4>(v)) return json{v4->x, v4->y, v4->z, v4->w};
  return nullptr;
}

json NetworkJson(const MaterialNetwork& net) {
  json nodes = json::object();
  for (const auto& [path, node] : net.nodes) {
    json params = json::object(), conns = json::object();
    for (const auto& [k, v] : node.parameters) params[k.GetString()] = ValueJson(v);
    for (const auto& [k, cs] : node.inputConnections) {
      for (const auto& c : cs) conns[k.GetString()].push_back({{"node", c.upstreamNode.GetString()}, {"output", c.upstreamOutputName.GetString()}});
    }
    nodes[path.GetString()] = {{"type", node.nodeTypeId.GetString()}, {"parameters", params}, {"connections", conns}};
  }
  json terms = json::object();
  for (const auto& [k, c] : net.terminals) terms[k.GetString()] = {{"node", c.upstreamNode.GetString()}, {"output", c.upstreamOutputName.GetString()}};
  return {{"nodes", nodes}, {"terminals", terms}};
}

std::string WriteJson(SceneDelegate& scene, const RenderIndex& index) {
  const auto& t = PrimTypeTokens();
  const auto& pv = PrimvarTokens();
  json rprims = json::array();
  for (const PrimPath& id : index.GetRprimIds()) {
    const glm::dmat4 m = scene.GetTransform(id);
    json xf = json::array();
    for (int c = 0; c < 4; ++c) {
      for (int r = 0; r < 4; ++r) xf.push_back(m[c][r]);
    }
    json primvars = json::object();
    for (const PrimvarDescriptor& d : scene.GetPrimvarDescriptors(id, Interpolation::Vertex)) {
      const Value v = scene.Get(id, d.name);
      std::size_t n = 0;
      std::visit([&](const auto& a) {
        using A = std::decay_t<decltype(a)>;
        if constexpr (std::is_same_v<A, ValueArray<glm::vec2>> || std::is_same_v<A, ValueArray<glm::vec3>> ||
                      std::is_same_v<A, ValueArray<glm::vec4>> || std::is_same_v<A, ValueArray<float>> || std::is_same_v<A, ValueArray<int>>) {
          n = a.size();
        }
      }, v);
      primvars[d.name.GetString()] = {{"interpolation", InterpolationName(d.interpolation)}, {"role", PrimvarRoleName(d.role)}, {"count", n}};
    }
    const MeshTopology topo = scene.GetMeshTopology(id);
    const Range3d ext = scene.GetExtent(id);
    rprims.push_back({{"id", id.GetString()},
                      {"type", index.GetRprimType(id).GetString()},
                      {"transform", xf},
                      {"visible", scene.GetVisible(id)},
                      {"doubleSided", scene.GetDoubleSided(id)},
                      {"material", scene.GetMaterialId(id).GetString()},
                      {"faces", topo.faceVertexCounts.size()},
                      {"faceVertexIndices", topo.faceVertexIndices.size()},
                      {"points", ValueGetOr(scene.Get(id, pv.points), ValueArray<glm::vec3>()).size()},
                      {"extent", ext.IsEmpty() ? json(nullptr) : json{{ext.min.x, ext.min.y, ext.min.z}, {ext.max.x, ext.max.y, ext.max.z}}},
                      {"primvars", primvars}});
  }
  json materials = json::object();
  for (const PrimPath& id : index.GetSprimIds(t.material)) materials[id.GetString()] = NetworkJson(scene.GetMaterialResource(id));
  json textures = json::array();
  for (const PrimPath& id : index.GetBprimIds(t.texture)) {
    textures.push_back({{"id", id.GetString()},
                        {"colorSpace", ValueGetOr(scene.Get(id, TextureTokens().colorSpace), Token()).GetString()},
                        {"sourcePath", ValueGetOr(scene.Get(id, TextureTokens().sourcePath), std::string())}});
  }
  json cameras = json::array(), lights = json::array();
  const auto& ct = CameraTokens();
  for (const PrimPath& id : index.GetSprimIds(t.camera)) {
    json c = {{"id", id.GetString()}};
    for (const Token& k : {ct.projection, ct.yfov, ct.aspectRatio, ct.xmag, ct.ymag, ct.znear, ct.zfar, ct.sourceName}) {
      const json v = ValueJson(scene.GetCameraParamValue(id, k));
      if (!v.is_null()) c[k.GetString()] = v;
    }
    cameras.push_back(c);
  }
  const auto& lt = LightTokens();
  for (const PrimPath& id : index.GetSprimIds(t.light)) {
    json l = {{"id", id.GetString()}};
    for (const Token& k : {lt.lightType, lt.color, lt.intensity, lt.range, lt.innerConeAngle, lt.outerConeAngle}) {
      const json v = ValueJson(scene.GetLightParamValue(id, k));
      if (!v.is_null()) l[k.GetString()] = v;
    }
    lights.push_back(l);
  }
  return json{{"generator", "hdgltf convert"}, {"rprims", rprims}, {"materials", materials}, {"textures", textures},
              {"cameras", cameras}, {"lights", lights}}
             .dump(1) + "\n";
}

}  // namespace

Expected<ConversionReport> ConvertScene(SceneDelegate& scene, const RenderIndex& index, const std::string& output) {
  ConversionReport report;
  const fs::path out(output);
  const std::string ext = out.extension().string();
  if (ext != ".usda" && ext != ".mtlx" && ext != ".json") {
    return MakeError(ErrorCode::InvalidValue, "unknown output format '" + ext + "' (use .usda, .mtlx or .json)", output);
  }
  const std::string relDir = out.stem().string() + "_textures";
  TextureFiles files(scene, out.parent_path() / relDir, relDir, report);
  std::string text;
  // KHR_materials_variants: the bindings of one variant are written, not variant sets.
  if (const std::vector<std::string> variants = scene.GetMaterialVariants(); !variants.empty() && ext != ".json") {
    std::string others;
    for (const std::string& v : variants) {
      if (v != scene.GetMaterialVariant()) others += (others.empty() ? "" : ", ") + v;
    }
    const std::string selected = scene.GetMaterialVariant();
    report.warnings.push_back("KHR_materials_variants: only the " + (selected.empty() ? std::string("default") : "'" + selected + "'") +
                              " material bindings are written; variants " + others + " are not (--variant selects one)");
  }
  if (ext == ".usda") text = WriteUsda(scene, index, files, report);
  else if (ext == ".mtlx") text = WriteMtlx(scene, index, files, report);
  else text = WriteJson(scene, index);
  // The document last and whole (a temporary renamed into place): its presence means the
  // textures it names are written.
  if (auto ok = io::WriteFileAtomically(output, text); !ok) return ok.error();
  report.files.insert(report.files.begin(), output);
  // One warning per distinct message.
  std::sort(report.warnings.begin(), report.warnings.end());
  report.warnings.erase(std::unique(report.warnings.begin(), report.warnings.end()), report.warnings.end());
  return report;
}

std::string ConvertFile(const std::string& input, const std::string& output, const SceneLoadOptions& load,
                        std::vector<std::string>& messages) {
  PluginRegistry& reg = PluginRegistry::GetInstance();
  auto type = reg.FindSceneDelegateForExtension(fs::path(input).extension().string());
  if (!type) {
    Error e = type.error();
    e.file = input;
    return e.ToString();
  }
  auto scene = reg.CreateSceneDelegate(type->typeName);
  if (!scene) return scene.error().ToString();
  SceneSource src;
  src.path = input;
  if (auto ok = (*scene)->Load(src, load); !ok) return ok.error().ToString();
  RecordingRenderDelegate rd;
  RenderIndex index(rd);
  (*scene)->Populate(index);
  auto report = ConvertScene(**scene, index, output);
  for (const Diagnostic& d : (*scene)->GetDiagnostics()) messages.push_back(d.ToString());
  if (!report) return report.error().ToString();
  for (const std::string& w : report->warnings) messages.push_back("warning: " + w);
  messages.push_back("wrote " + output + " (" + std::to_string(report->files.size()) + " files, " +
                     std::to_string(report->warnings.size()) + " warnings)");
  return {};
}

namespace {
bool KnownFormat(const std::string& ext) { return ext == ".usda" || ext == ".mtlx" || ext == ".json"; }
}  // namespace

int RunConvert(const std::string& input, const std::string& output, const std::string& variant) {
  const std::string ext = fs::path(output).extension().string();
  if (!KnownFormat(ext)) {
    std::cerr << "hdgltf: " << output << ": unknown output format '" << ext << "' (use .usda, .mtlx or .json)\n";
    return 2;
  }
  std::vector<std::string> messages;
  SceneLoadOptions load;
  load.materialVariant = variant;
  const std::string error = ConvertFile(input, output, load, messages);
  for (const std::string& m : messages) std::cerr << "hdgltf: " << m << "\n";
  if (!error.empty()) {
    std::cerr << "hdgltf: " << error << "\n";
    return 1;
  }
  return 0;
}

int RunConvertBatch(const std::vector<std::string>& inputs, const std::string& outDir, const std::string& format, int jobs) {
  if (!KnownFormat("." + format)) {
    std::cerr << "hdgltf: unknown format '" << format << "' (usda, mtlx, json)\n";
    return 2;
  }
  std::vector<std::string> missing;
  const std::vector<std::string> files = ExpandInputs(inputs, missing);
  std::error_code ec;
  fs::create_directories(outDir, ec);
  if (ec) {
    std::cerr << "hdgltf: " << outDir << ": " << ec.message() << "\n";
    return 1;
  }
  // Outputs named by stem; repeated stems get the input's index to stay distinct.
  std::vector<std::string> outputs(files.size());
  std::map<std::string, int> stems;
  for (std::size_t i = 0; i < files.size(); ++i) {
    std::string stem = fs::path(files[i]).stem().string();
    if (stems[stem]++) stem += "_" + std::to_string(i);
    outputs[i] = (fs::path(outDir) / (stem + "." + format)).string();
  }
  const std::vector<std::string> errors = RunBatch(files, jobs, false, [&](std::size_t k) {
    std::vector<std::string> messages;
    return ConvertFile(files[k], outputs[k], {}, messages);
  });
  std::size_t failed = missing.size();
  for (const std::string& e : errors) failed += !e.empty();
  std::printf("%zu files, %zu converted, %zu failed\n", files.size() + missing.size(), files.size() + missing.size() - failed, failed);
  for (const std::string& e : errors) {
    if (!e.empty()) std::printf("  %s\n", e.c_str());
  }
  for (const std::string& m : missing) std::printf("  %s: no such file\n", m.c_str());
  return failed ? 1 : 0;
}

}  // namespace hdgltf::cli
