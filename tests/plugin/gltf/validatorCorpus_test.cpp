// The validation pass over every third-party corpus file (../shared/corpus, skipped when
// absent): each file's verdict (loads, and the error codes of the pass) must equal
// tests/data/corpus_validation.json. HDGLTF_UPDATE_BASELINES=1 rewrites the record.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>

#include <nlohmann/json.hpp>

#include "gltfSceneDelegate.h"

using namespace hdgltf;
namespace fs = std::filesystem;
using json = nlohmann::json;

TEST(ValidatorCorpus, EveryFileKeepsItsRecordedVerdict) {
  const fs::path corpus(HDGLTF_CORPUS_DIR);
  if (!fs::is_directory(corpus)) GTEST_SKIP() << "corpus not found at " << corpus;
  std::vector<fs::path> files;
  for (const char* folder : {"blender-io", "ms-gltf-sdk/Resources", "tinygltf", "fastgltf", "khronos-sample-models", "gltf-transform", "pmndrs"}) {
    if (!fs::is_directory(corpus / folder)) continue;
    for (const auto& e : fs::recursive_directory_iterator(corpus / folder)) {
      const std::string ext = e.path().extension().string();
      if (e.is_regular_file() && (ext == ".gltf" || ext == ".glb")) files.push_back(e.path());
    }
  }
  std::sort(files.begin(), files.end());
  json verdicts = json::object();
  std::size_t valid = 0;
  for (const fs::path& file : files) {
    gltf::GltfSceneDelegate d;
    SceneSource src;
    src.path = file.string();
    SceneLoadOptions options;
    options.validate = true;
    const bool loads = bool(d.Load(src, options));
    std::set<std::string> errors;
    for (const Diagnostic& m : d.GetValidationMessages()) {
      if (m.severity == Severity::Error) errors.insert(m.code);
    }
    valid += errors.empty();
    verdicts[fs::relative(file, corpus).generic_string()] = {{"loads", loads}, {"errors", errors}};
  }
  const fs::path record = fs::path(HDGLTF_TEST_DATA_DIR) / "corpus_validation.json";
  if (std::getenv("HDGLTF_UPDATE_BASELINES")) {
    std::ofstream(record) << json({{"files", verdicts}}).dump(1) << "\n";
    GTEST_SKIP() << "rewrote " << record;
  }
  std::ifstream in(record);
  ASSERT_TRUE(in) << record << " missing (HDGLTF_UPDATE_BASELINES=1 writes it)";
  const json expected = json::parse(in)["files"];
  for (auto it = verdicts.begin(); it != verdicts.end(); ++it) {
    EXPECT_EQ(expected.value(it.key(), json()), it.value()) << it.key();
  }
  EXPECT_EQ(expected.size(), verdicts.size()) << "files added to or removed from the corpus";
  std::cout << "validated " << files.size() << " corpus files: " << valid << " without errors\n";
}
