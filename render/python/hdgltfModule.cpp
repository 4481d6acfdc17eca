// The `hdgltf` Python module (pybind11 + numpy): open a scene through the plugin registry,
// list its prims and data, edit material inputs, transforms and visibility (only what changed
// re-syncs), render to numpy arrays or files, convert to USD/MaterialX/JSON.
// Usage: docs/python.md.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <unordered_map>
#include <vector>

#include "convert.h"
#include "gltfWriter.h"
#include "scaleScene.h"
#include "host.h"
#include "hdgltf/schema/pluginRegistry.h"
#include "hdgltf/schema/tokens.h"
#include "imageOutput.h"

namespace py = pybind11;
using namespace hdgltf;

namespace {

[[noreturn]] void Throw(const Error& e) { throw std::runtime_error(e.ToString()); }

PrimPath ParsePath(const std::string& s) {
  auto p = PrimPath::Parse(s);
  if (!p) Throw(p.error());
  return *p;
}

py::object ToPython(const Value& v) {
  if (auto* b = ValueGet<bool>(v)) return py::bool_(*b);
  if (auto* i = ValueGet<int>(v)) return py::int_(*i);
  if (auto* f = ValueGet<float>(v)) return py::float_(*f);
  if (auto* d = ValueGet<double>(v)) return py::float_(*d);
  if (auto* s = ValueGet<std::string>(v)) return py::str(*s);
  if (auto* t = ValueGet<Token>(v)) return py::str(t->GetString());
  if (auto* p = ValueGet<PrimPath>(v)) return py::str(p->GetString());
  if (auto* v2 = ValueGet<glm::vec2>(v)) return py::make_tuple(v2->x, v2->y);
  if (auto* v3 = ValueGet<glm::vec3>(v)) return py::make_tuple(v3->x, v3->y, v3->z);
  if (auto* v4 = ValueGet<glm::vec4>(v)) return py::make_tuple(v4->x, v4->y, v4->z, v4->w);
  auto array = [](const auto& a, py::ssize_t comps) {
    py::array_t<float> out({py::ssize_t(a.size()), comps});
    std::memcpy(out.mutable_data(), a.data(), a.size() * comps * sizeof(float));
    return py::object(std::move(out));
  };
  if (auto* a = ValueGet<ValueArray<glm::vec2>>(v)) return array(*a, 2);
  if (auto* a = ValueGet<ValueArray<glm::vec3>>(v)) return array(*a, 3);
  if (auto* a = ValueGet<ValueArray<glm::vec4>>(v)) return array(*a, 4);
  if (auto* a = ValueGet<ValueArray<float>>(v)) {
    py::array_t<float> out(py::ssize_t(a->size()));
    std::memcpy(out.mutable_data(), a->data(), a->size() * sizeof(float));
    return std::move(out);
  }
  if (auto* a = ValueGet<ValueArray<int>>(v)) return py::cast(std::vector<int>(a->begin(), a->end()));
  return py::none();
}

// Python value -> Value of the type the node input already has (float, color, vector...).
Value FromPython(const py::handle& h) {
  if (py::isinstance<py::bool_>(h)) return h.cast<bool>();
  if (py::isinstance<py::int_>(h)) return float(h.cast<int>());
  if (py::isinstance<py::float_>(h)) return h.cast<float>();
  if (py::isinstance<py::str>(h)) return h.cast<std::string>();
  std::vector<float> v = h.cast<std::vector<float>>();
  if (v.size() == 2) return glm::vec2(v[0], v[1]);
  if (v.size() == 3) return glm::vec3(v[0], v[1], v[2]);
  if (v.size() == 4) return glm::vec4(v[0], v[1], v[2], v[3]);
  throw std::invalid_argument("expected a number, a string or a sequence of 2-4 numbers");
}

// The text of every path in `ids`, summed without building it (each distinct ancestor is
// measured once); the path strings of a deep hierarchy grow as nodes x depth.
std::size_t PathTextBytes(const std::vector<PrimPath>& ids) {
  std::unordered_map<PrimPath, std::size_t> length;  // text length per node
  std::size_t total = 0;
  std::vector<PrimPath> up;
  for (const PrimPath& id : ids) {
    PrimPath p = id;
    while (!p.IsEmpty() && !p.IsRoot() && !length.count(p)) {
      up.push_back(p);
      p = p.GetParent();
    }
    std::size_t base = p.IsEmpty() || p.IsRoot() ? 0 : length[p];
    for (auto it = up.rbegin(); it != up.rend(); ++it) base = length[*it] = base + 1 + it->GetName().GetString().size();
    up.clear();
    total += length.count(id) ? length[id] : 1;
  }
  return total;
}

// Python lists of path strings are refused beyond this size (a 10^5-deep chain's paths
// alone would be 5 GB): an error, not an unbounded allocation.
constexpr std::size_t kPathTextLimit = std::size_t(256) << 20;
void CheckPathText(const std::vector<PrimPath>& ids, const char* what) {
  const std::size_t bytes = PathTextBytes(ids);
  if (bytes > kPathTextLimit) {
    throw std::length_error(std::string(what) + ": the " + std::to_string(ids.size()) + " prim paths would take " +
                            std::to_string(bytes >> 20) + " MiB of text (limit " + std::to_string(kPathTextLimit >> 20) +
                            " MiB; a hierarchy this deep is better walked by node name, see docs/python.md)");
  }
}

class Scene {
 public:
  Scene(const std::string& path, const py::object& scene, std::optional<double> time, const std::string& variant)
      : _host(PluginRegistry::GetInstance()) {
    SceneSource src;
    src.path = path;
    SceneLoadOptions opts;
    opts.materialVariant = variant;
    if (py::isinstance<py::str>(scene)) opts.sceneName = scene.cast<std::string>();
    else if (!scene.is_none()) opts.sceneIndex = scene.cast<int>();
    if (time) {
      if (*time < 0.0) throw std::invalid_argument("time must be >= 0 seconds");
      opts.time = *time;
    }
    if (auto ok = _host.Open(src, opts); !ok) Throw(ok.error());
    if (auto ok = _host.CreateRenderer(); !ok) Throw(ok.error());
  }

  py::list Prims() const {
    py::list out;
    RenderIndex& index = *_host.GetRenderIndex();
    const std::vector<PrimPath> ids = index.GetRprimIds();
    CheckPathText(ids, "prims()");
    for (const PrimPath& id : ids) {
      py::dict d;
      d["path"] = id.GetString();
      d["type"] = index.GetRprimType(id).GetString();
      d["material"] = _host.GetSceneDelegate()->GetMaterialId(id).GetString();
      d["visible"] = _host.GetSceneDelegate()->GetVisible(id);
      out.append(d);
    }
    return out;
  }
  std::vector<std::string> Ids(const Token& type) const {
    std::vector<std::string> out;
    for (const PrimPath& id : _host.GetRenderIndex()->GetSprimIds(type)) out.push_back(id.GetString());
    return out;
  }
  std::vector<std::string> Textures() const {
    std::vector<std::string> out;
    for (const PrimPath& id : _host.GetRenderIndex()->GetBprimIds(PrimTypeTokens().texture)) out.push_back(id.GetString());
    return out;
  }
  py::object Get(const std::string& prim, const std::string& key) const {
    return ToPython(_host.GetSceneDelegate()->Get(ParsePath(prim), Token(key)));
  }
  py::array_t<double> Transform(const std::string& prim) const {
    const glm::dmat4 m = _host.GetSceneDelegate()->GetTransform(ParsePath(prim));
    py::array_t<double> out({4, 4});
    auto r = out.mutable_unchecked<2>();
    for (int row = 0; row < 4; ++row) {
      for (int col = 0; col < 4; ++col) r(row, col) = m[col][row];  // numpy: row-major, column vectors
    }
    return out;
  }
  py::dict Network(const std::string& material) const {
    const MaterialNetwork net = _host.GetSceneDelegate()->GetMaterialResource(ParsePath(material));
    py::dict nodes;
    for (const auto& [path, node] : net.nodes) {
      py::dict params, conns;
      for (const auto& [k, v] : node.parameters) params[py::str(k.GetString())] = ToPython(v);
      for (const auto& [k, cs] : node.inputConnections) {
        if (!cs.empty()) conns[py::str(k.GetString())] = py::make_tuple(cs.front().upstreamNode.GetString(), cs.front().upstreamOutputName.GetString());
      }
      py::dict n;
      n["type"] = node.nodeTypeId.GetString();
      n["parameters"] = params;
      n["connections"] = conns;
      nodes[py::str(path.GetString())] = n;
    }
    py::dict out;
    out["nodes"] = nodes;
    auto t = net.terminals.find(MaterialTerminalTokens().surface);
    out["surface"] = t == net.terminals.end() ? std::string() : t->second.upstreamNode.GetString();
    return out;
  }
  void SetMaterialInput(const std::string& node, const std::string& input, const py::object& value) {
    if (auto ok = _host.GetSceneDelegate()->SetMaterialParameter(ParsePath(node), Token(input), FromPython(value)); !ok) Throw(ok.error());
  }
  void SetTransform(const std::string& node, const py::array_t<double>& m) {
    if (m.ndim() != 2 || m.shape(0) != 4 || m.shape(1) != 4) throw std::invalid_argument("expected a 4x4 matrix");
    auto r = m.unchecked<2>();
    glm::dmat4 local;
    for (int row = 0; row < 4; ++row) {
      for (int col = 0; col < 4; ++col) local[col][row] = r(row, col);
    }
    if (auto ok = _host.GetSceneDelegate()->SetNodeLocalTransform(node, local); !ok) Throw(ok.error());
  }
  void SetVariant(const std::string& name) {
    if (auto ok = _host.GetSceneDelegate()->SetMaterialVariant(name); !ok) Throw(ok.error());
  }
  std::vector<std::string> Variants() const { return _host.GetSceneDelegate()->GetMaterialVariants(); }
  std::string Variant() const { return _host.GetSceneDelegate()->GetMaterialVariant(); }
  void SetVisible(const std::string& node, bool visible) {
    if (auto ok = _host.GetSceneDelegate()->SetNodeVisible(node, visible); !ok) Throw(ok.error());
  }
  void SetImage(const std::string& image, const py::bytes& encoded) {
    const std::string_view b = encoded;
    std::vector<std::uint8_t> bytes(b.begin(), b.end());
    if (auto ok = _host.GetSceneDelegate()->SetImage(image, std::move(bytes)); !ok) Throw(ok.error());
  }

  cli::Frame RenderFrame(int width, int height, const std::string& camera, int msaa, const std::string& view) {
    cli::RenderOptions o;
    o.width = width;
    o.height = height;
    o.camera = camera;
    o.msaa = msaa;
    o.view = view;
    auto frame = _host.Render(o);
    if (!frame) Throw(frame.error());
    return std::move(*frame);
  }
  py::array_t<float> Render(int width, int height, const std::string& aov, const std::string& camera, int msaa,
                            const std::string& view) {
    cli::Frame f = RenderFrame(width, height, camera, msaa, view);
    for (const auto& a : f.aovs) {
      if (a.name != aov) continue;
      py::array_t<float> out({py::ssize_t(f.height), py::ssize_t(f.width), py::ssize_t(a.channels)});
      std::memcpy(out.mutable_data(), a.pixels.data(), a.pixels.size() * sizeof(float));
      return out;
    }
    throw std::invalid_argument("no AOV '" + aov + "' (color = scene-linear, displayColor = display-referred)");
  }
  void RenderToFile(const std::string& path, int width, int height, const std::string& camera, int msaa, const std::string& view) {
    cli::Frame f = RenderFrame(width, height, camera, msaa, view);
    const bool png = path.size() > 4 && path.substr(path.size() - 4) == ".png";
    std::vector<io::ImageLayer> layers;
    for (const auto& a : f.aovs) {
      if ((a.name == "displayColor") != png) continue;
      layers.push_back({a.name == "displayColor" ? "color" : a.name, {"R", "G", "B", "A"}, a.channels, a.pixels});
    }
    if (auto ok = io::WriteImage(path, f.width, f.height, layers, {{"hdgltf:camera", f.cameraDescription}}, f.workingSpace); !ok) {
      Throw(ok.error());
    }
  }
  std::vector<std::string> Convert(const std::string& output) {
    auto r = cli::ConvertScene(*_host.GetSceneDelegate(), *_host.GetRenderIndex(), output);
    if (!r) Throw(r.error());
    return r->warnings;
  }
  py::dict SyncCounts() const {
    py::dict out;
    RenderIndex& index = *_host.GetRenderIndex();
    const std::vector<PrimPath> ids = index.GetRprimIds();
    CheckPathText(ids, "sync_counts()");
    for (const PrimPath& id : ids) out[py::str(id.GetString())] = index.GetRprim(id)->GetSyncCount();
    for (const PrimPath& id : index.GetSprimIds(PrimTypeTokens().material)) {
      out[py::str(id.GetString())] = index.GetSprim(PrimTypeTokens().material, id)->GetSyncCount();
    }
    for (const PrimPath& id : index.GetBprimIds(PrimTypeTokens().texture)) {
      out[py::str(id.GetString())] = index.GetBprim(PrimTypeTokens().texture, id)->GetSyncCount();
    }
    return out;
  }
  py::dict Stats() const {
    py::dict out;
    for (const auto& [k, v] : _host.GetRenderDelegate()->GetRenderStats()) out[py::str(k)] = ToPython(v);
    return out;
  }
  std::vector<std::string> Diagnostics() const {
    std::vector<std::string> out;
    for (const Diagnostic& d : _host.GetSceneDelegate()->GetDiagnostics()) out.push_back(d.ToString());
    return out;
  }

 private:
  mutable cli::Host _host;
};

void WriteTestScene(const std::string& name, const std::string& path, long long nodes) {
  namespace sg = hdgltf::scenegen;
  sg::ScaleSceneSpec spec;
  if (sg::ParseHierarchy(name, spec.hierarchy)) {
    if (nodes < 1) throw std::invalid_argument("nodes must be >= 1");
    spec.nodes = nodes;
    if (!sg::WriteScaleScene(spec, path)) throw std::runtime_error(path + ": cannot write");
    return;
  }
  sg::GltfWriter w = name == "demo"        ? sg::BuildDemoScene()
                     : name == "materials" ? sg::BuildMaterialSheetScene()
                     : name == "quad"      ? sg::BuildTexturedQuadScene()
                     : name == "hierarchy" ? sg::BuildHierarchyScene()
                     : name == "lights"    ? sg::BuildPunctualLightsScene()
                     : name == "variants"  ? sg::BuildMaterialVariantsScene()
                                           : throw std::invalid_argument("unknown scene '" + name +
                                                                         "' (demo, materials, quad, hierarchy, lights, variants, flat, chain, tree)");
  if (!w.Write(path)) throw std::runtime_error(path + ": cannot write");
}

}  // namespace

PYBIND11_MODULE(hdgltf, m) {
  m.doc() = "hdgltf: glTF 2.0 scenes through a Hydra-style render index; headless rendering, conversion, edits";
  m.def("write_test_scene", &WriteTestScene, py::arg("name"), py::arg("path"), py::arg("nodes") = 1000,
        "Writes one of hdgltf's generated scenes (demo, materials, quad, hierarchy, lights, variants) as .glb/.gltf, or a large "
        "one (flat, chain, tree: `nodes` nodes, one triangle each) as .gltf");
  py::class_<Scene>(m, "Scene")
      .def(py::init<const std::string&, const py::object&, std::optional<double>, const std::string&>(), py::arg("path"),
           py::arg("scene") = py::none(), py::arg("time") = py::none(), py::arg("variant") = "",
           "Opens a .gltf/.glb through the plugin registry (raises RuntimeError naming file and JSON pointer). "
           "scene: index or name (default: the asset's default scene); time: pose every animation at this time in seconds; "
           "variant: the material variant (KHR_materials_variants) to load with (default: the default bindings)")
      .def("variants", &Scene::Variants, "Material variant names (KHR_materials_variants), in order")
      .def("variant", &Scene::Variant, "The selected material variant ('' = the default bindings)")
      .def("set_variant", &Scene::SetVariant, py::arg("name"),
           "Selects a material variant by name ('' = the default bindings); only the prims whose material changes re-sync")
      .def("prims", &Scene::Prims, "Rprims: list of dicts with path, type, material, visible")
      .def("materials", [](const Scene& s) { return s.Ids(PrimTypeTokens().material); })
      .def("cameras", [](const Scene& s) { return s.Ids(PrimTypeTokens().camera); })
      .def("lights", [](const Scene& s) { return s.Ids(PrimTypeTokens().light); })
      .def("textures", &Scene::Textures)
      .def("get", &Scene::Get, py::arg("prim"), py::arg("key"),
           "Named data of a prim: 'points', 'normals', 'st0', 'color0' (numpy float32 arrays), ...")
      .def("transform", &Scene::Transform, py::arg("prim"), "World transform (4x4 numpy, column vectors)")
      .def("material_network", &Scene::Network, py::arg("material"))
      .def("set_material_input", &Scene::SetMaterialInput, py::arg("node"), py::arg("input"), py::arg("value"))
      .def("set_transform", &Scene::SetTransform, py::arg("node"), py::arg("matrix"), "Local transform of a glTF node, by name")
      .def("set_visible", &Scene::SetVisible, py::arg("node"), py::arg("visible"))
      .def("set_image", &Scene::SetImage, py::arg("image"), py::arg("data"),
           "Replaces a glTF image (by name or index) with encoded bytes (PNG, JPEG, ...)")
      .def("render", &Scene::Render, py::arg("width") = 960, py::arg("height") = 540, py::arg("aov") = "displayColor",
           py::arg("camera") = "", py::arg("msaa") = 4, py::arg("view") = "",
           "Renders; returns (height, width, 4) float32: 'displayColor' (display-referred) or 'color' (scene-linear)")
      .def("render_to_file", &Scene::RenderToFile, py::arg("path"), py::arg("width") = 960, py::arg("height") = 540,
           py::arg("camera") = "", py::arg("msaa") = 4, py::arg("view") = "")
      .def("convert", &Scene::Convert, py::arg("output"), "Writes .usda / .mtlx / .json; returns the warnings")
      .def("sync_counts", &Scene::SyncCounts, "How many times each rprim, material and texture was synced")
      .def("stats", &Scene::Stats)
      .def("diagnostics", &Scene::Diagnostics);
}
