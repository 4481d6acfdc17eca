// splitLoad.h: tinygltf's own parse of `nodes` and `materials` in chunks on other threads
// must give the model a whole-document load gives, and fall back to one when it cannot.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>
#include <tiny_gltf.h>

#include "splitLoad.h"

using namespace hdgltf::gltf;
namespace fs = std::filesystem;

namespace {

bool NoImages(tinygltf::Image*, const int, std::string*, std::string*, int, int, const unsigned char*, int, void*) { return true; }

// Corpus buffers are read by plain files only, at most 64 MiB: tinygltf's own reader sizes a
// directory (a uri of ".") as 2^63 bytes, which the sanitizer build aborts on.
bool Exists(const std::string& path, void*) { return fs::is_regular_file(path); }
std::string Expand(const std::string& path, void*) { return path; }
bool ReadPlainFile(std::vector<unsigned char>* out, std::string* err, const std::string& path, void*) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec) || fs::file_size(path, ec) > (std::uintmax_t(64) << 20)) {
    if (err) *err += "not read: " + path + "\n";
    return false;
  }
  std::ifstream in(path, std::ios::binary);
  out->assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  return true;
}
bool NoWrite(std::string*, const std::string&, const std::vector<unsigned char>&, void*) { return false; }

struct Loaded {
  bool ok = false;
  std::string err, warn;
  tinygltf::Model model;
  SplitLoadStats stats;
};

Loaded Load(const std::string& text, bool split, const SplitLoadOptions& options = {}) {
  tinygltf::TinyGLTF loader;
  loader.SetImageLoader(&NoImages, nullptr);
  Loaded l;
  if (split) {
    l.ok = LoadAsciiSplit(loader, &l.model, &l.err, &l.warn, text, "", options, &l.stats);
  } else {
    l.ok = loader.LoadASCIIFromString(&l.model, &l.err, &l.warn, text.data(), unsigned(text.size()), "");
  }
  return l;
}

SplitLoadOptions Small() {
  SplitLoadOptions o;
  o.minElements = 4;
  o.elementsPerChunk = 7;
  return o;
}

// Nodes and materials with every member tinygltf reads, odd ones included: escapes and
// brackets inside strings, a matrix beside TRS, a non-number in an array, extras, extensions.
std::string Document(int nodes, int materials) {
  nlohmann::json doc = {{"asset", {{"version", "2.0"}}}, {"scene", 0}};
  doc["scenes"] = {{{"nodes", {0}}}};
  for (int i = 0; i < nodes; ++i) {
    nlohmann::json n = {{"name", "n" + std::to_string(i) + (i % 5 == 0 ? " \"q\" [x] {y} \\ \u00e9" : "")}};
    if (i + 1 < nodes && i % 3 == 0) n["children"] = {i + 1};
    if (i % 4 == 0) n["matrix"] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, i, 0.5, -2, 1};
    if (i % 4 == 1) n["translation"] = {i, 1e-3, -7.25};
    if (i % 4 == 2) n["rotation"] = {0, 0, 0.7071067811865476, 0.7071067811865476};
    if (i % 4 == 3) n["scale"] = {1, "two", 3};
    if (i % 6 == 0) n["mesh"] = 0;
    if (i % 9 == 0) n["weights"] = {0.25, 0.75};
    if (i % 10 == 0) n["extras"] = {{"tag", "x]}"}, {"list", {1, {{"deep", true}}, nullptr}}};
    if (i % 11 == 0) n["extensions"] = {{"KHR_node_visibility", {{"visible", i % 2 == 0}}}};
    doc["nodes"].push_back(n);
  }
  for (int i = 0; i < materials; ++i) {
    nlohmann::json m = {{"name", "m" + std::to_string(i)},
                        {"pbrMetallicRoughness", {{"baseColorFactor", {0.1 * (i % 10), 0.5, 0.25, 1}}, {"roughnessFactor", 0.5}}}};
    if (i % 2) m["doubleSided"] = true;
    if (i % 3 == 0) m["alphaMode"] = "MASK";
    if (i % 5 == 0) m["extensions"] = {{"KHR_materials_ior", {{"ior", 1.4}}}};
    doc["materials"].push_back(m);
  }
  doc["meshes"] = {{{"primitives", {{{"attributes", {{"POSITION", 0}}}, {"material", 0}}}}}};
  doc["accessors"] = {{{"componentType", 5126}, {"count", 3}, {"type", "VEC3"}}};
  return doc.dump(nodes % 2 ? -1 : 1);
}

}  // namespace

TEST(SplitLoad, FindsTopLevelArraysLexically) {
  const std::string text = R"( { "a" : "nodes]}" , "nodes" : [ {"name":"x\"]"} , {"c":[1,[2]]}, {} ] ,"materials":{}, "z":[1] } )";
  auto found = FindTopLevelArrays(text, {"nodes", "materials"});
  ASSERT_TRUE(found);
  ASSERT_EQ(found->size(), 1u);  // materials is not an array: left to the parser
  const ArrayElements& a = (*found)[0];
  EXPECT_EQ(a.member, "nodes");
  ASSERT_EQ(a.starts.size(), 3u);
  EXPECT_EQ(text.substr(a.starts[0], a.ends[0] - a.starts[0]), R"({"name":"x\"]"})");
  EXPECT_EQ(text.substr(a.starts[1], a.ends[1] - a.starts[1]), R"({"c":[1,[2]]})");
  EXPECT_EQ(text.substr(a.starts[2], a.ends[2] - a.starts[2]), "{}");
  EXPECT_EQ(text[a.begin], '[');
  EXPECT_EQ(text[a.end - 1], ']');
  // Any value, with elements or without.
  auto values = ScanTopLevelMembers(text, {"a", "materials", "z", "missing"}, false);
  ASSERT_TRUE(values);
  ASSERT_EQ(values->size(), 3u);
  EXPECT_EQ(text.substr((*values)[0].begin, (*values)[0].end - (*values)[0].begin), R"("nodes]}")");
  EXPECT_EQ(text.substr((*values)[1].begin, (*values)[1].end - (*values)[1].begin), "{}");
  EXPECT_EQ(text.substr((*values)[2].begin, (*values)[2].end - (*values)[2].begin), "[1]");
  EXPECT_TRUE((*values)[2].isArray);
  EXPECT_TRUE((*values)[2].starts.empty());
  // Not for this scan: an escaped key (it could spell "nodes"), a member named twice, a
  // value that does not end, two values without a comma, no object at all.
  for (const char* bad : {R"({"nod\u0065s":[{}]})", R"({"nodes":[{}],"nodes":[]})", R"({"nodes":[{}, {"a":1})",
                          R"({"nodes":[{} {}]})", R"([{"nodes":[]}])", ""}) {
    EXPECT_FALSE(FindTopLevelArrays(bad, {"nodes"})) << bad;
  }
}

TEST(SplitLoad, ChunksGiveTheWholeDocumentsModel) {
  for (const auto& [nodes, materials] : {std::pair{60, 45}, std::pair{3, 80}, std::pair{100, 0}}) {
    const std::string text = Document(nodes, materials);
    const Loaded whole = Load(text, false);
    const Loaded split = Load(text, true, Small());
    ASSERT_TRUE(whole.ok) << whole.err;
    ASSERT_TRUE(split.ok) << split.err;
    EXPECT_TRUE(split.stats.split);
    EXPECT_FALSE(split.stats.fellBack);
    EXPECT_GT(split.stats.chunks, 1u);
    ASSERT_EQ(split.model.nodes.size(), std::size_t(nodes));
    EXPECT_TRUE(split.model == whole.model) << nodes << " nodes, " << materials << " materials";
    for (int i = 0; i < nodes; ++i) ASSERT_TRUE(split.model.nodes[i] == whole.model.nodes[i]) << "node " << i;
    EXPECT_EQ(split.warn, whole.warn);
  }
  // Below the threshold nothing is split.
  const Loaded small = Load(Document(20, 5), true);
  EXPECT_TRUE(small.ok);
  EXPECT_FALSE(small.stats.split);
}

TEST(SplitLoad, FallsBackToTheWholeDocumentWithTinygltfsMessage) {
  // A node that is not an object, and an error in the rest of the document: each message is
  // the one a whole-document load gives.
  std::string badNode = Document(31, 0);  // odd: written compact
  badNode.replace(badNode.find("\"nodes\":[") + 9, 0, "7,");
  std::string badRest = Document(31, 0);
  badRest.replace(badRest.find("\"accessors\":[") + 13, 0, "3,");
  for (const std::string& text : {badNode, badRest}) {
    const Loaded whole = Load(text, false);
    const Loaded split = Load(text, true, Small());
    EXPECT_FALSE(whole.ok);
    EXPECT_FALSE(split.ok);
    EXPECT_TRUE(split.stats.fellBack);
    EXPECT_EQ(split.err, whole.err);
  }
}

TEST(SplitLoad, EveryCorpusDocumentLoadsAsAWhole) {
  const fs::path corpus(HDGLTF_CORPUS_DIR);
  if (!fs::is_directory(corpus)) GTEST_SKIP() << "corpus not found at " << corpus;
  int compared = 0, splitUp = 0;
  for (const auto& e : fs::recursive_directory_iterator(corpus)) {
    if (!e.is_regular_file() || e.path().extension() != ".gltf") continue;
    std::ifstream in(e.path(), std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    const std::string text = ss.str();
    tinygltf::TinyGLTF loader;
    loader.SetImageLoader(&NoImages, nullptr);
    loader.SetFsCallbacks({&Exists, &Expand, &ReadPlainFile, &NoWrite, nullptr});
    Loaded whole, split;
    const std::string base = e.path().parent_path().string();
    // (tinygltf throws on a few hostile files, e.g. a huge byteLength: both ways alike.)
    try {
      whole.ok = loader.LoadASCIIFromString(&whole.model, &whole.err, &whole.warn, text.data(), unsigned(text.size()), base);
    } catch (const std::exception& x) {
      whole.err = std::string("threw: ") + x.what();
    }
    try {
      split.ok = LoadAsciiSplit(loader, &split.model, &split.err, &split.warn, text, base, Small(), &split.stats);
    } catch (const std::exception& x) {
      split.err = std::string("threw: ") + x.what();
    }
    EXPECT_EQ(split.ok, whole.ok) << e.path();
    EXPECT_EQ(split.err, whole.err) << e.path();
    EXPECT_TRUE(split.model == whole.model) << e.path();
    ++compared;
    if (split.stats.split && !split.stats.fellBack) ++splitUp;
  }
  EXPECT_GT(compared, 50);
  EXPECT_GT(splitUp, 20);
}
