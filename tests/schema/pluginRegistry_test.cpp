#include "hdgltf/schema/pluginRegistry.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

using namespace hdgltf;
namespace fs = std::filesystem;

namespace {

// A fresh directory with one plugInfo.json naming `library` for `typeName`.
std::string MakePluginDir(const std::string& name, const std::string& library, const std::string& typeName,
                          const std::string& base = "SceneDelegatePlugin", int priority = 1) {
  const fs::path dir = fs::temp_directory_path() / ("hdgltf_plugins_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir / name);
  std::ofstream(dir / name / "plugInfo.json") << R"({"Plugins":[{"Type":"library","Name":")" << name
                                               << R"(","LibraryPath":")" << library << R"(","Info":{"Types":{")" << typeName
                                               << R"(":{"bases":[")" << base << R"("],"priority":)" << priority
                                               << R"(,"fileExtensions":["tst"]}}}}]})";
  return dir.string();
}

std::string WriteManifest(const std::string& name, const std::string& text) {
  const fs::path p = fs::temp_directory_path() / (name + "_" + std::to_string(::getpid()) + ".json");
  std::ofstream(p) << text;
  return p.string();
}

}  // namespace

TEST(PluginRegistry, FindsTypesFromManifestsAndLoadsLazily) {
  PluginRegistry reg({MakePluginDir("good", HDGLTF_TEST_PLUGIN_GOOD_PATH, "TestSceneDelegate")});
  EXPECT_TRUE(reg.GetManifestErrors().empty());
  auto info = reg.FindSceneDelegateForExtension(".TST");
  ASSERT_TRUE(info) << info.error().ToString();
  EXPECT_EQ(info->typeName, Token("TestSceneDelegate"));
  EXPECT_FALSE(reg.IsLoaded(info->typeName));  // found, not loaded yet
  auto delegate = reg.CreateSceneDelegate(info->typeName);
  ASSERT_TRUE(delegate) << delegate.error().ToString();
  EXPECT_NE(delegate->get(), nullptr);
  EXPECT_TRUE(reg.IsLoaded(info->typeName));
}

TEST(PluginRegistry, MissingLibraryNamesTheManifest) {
  const std::string dir = MakePluginDir("missing", "libDoesNotExist.so", "MissingDelegate");
  PluginRegistry reg({dir});
  auto d = reg.CreateSceneDelegate(Token("MissingDelegate"));
  ASSERT_FALSE(d);
  EXPECT_EQ(d.error().code, ErrorCode::LibraryLoad);
  EXPECT_NE(d.error().file.find("plugInfo.json"), std::string::npos);
  EXPECT_NE(d.error().message.find("libDoesNotExist.so"), std::string::npos);
}

TEST(PluginRegistry, MissingEntryPointIsAnError) {
  PluginRegistry reg({MakePluginDir("noentry", HDGLTF_TEST_PLUGIN_NOENTRY_PATH, "NoEntryDelegate")});
  auto d = reg.CreateSceneDelegate(Token("NoEntryDelegate"));
  ASSERT_FALSE(d);
  EXPECT_EQ(d.error().code, ErrorCode::MissingEntryPoint);
  EXPECT_NE(d.error().message.find("HdGltfGetPluginApi"), std::string::npos);
}

TEST(PluginRegistry, InterfaceVersionMismatchIsAnError) {
  PluginRegistry reg({MakePluginDir("badversion", HDGLTF_TEST_PLUGIN_BADVERSION_PATH, "TestSceneDelegate")});
  auto d = reg.CreateSceneDelegate(Token("TestSceneDelegate"));
  ASSERT_FALSE(d);
  EXPECT_EQ(d.error().code, ErrorCode::InterfaceVersion);
  EXPECT_NE(d.error().message.find("interface version"), std::string::npos);
}

TEST(PluginRegistry, MalformedManifestsAreReportedWithFileAndPointer) {
  const std::string notJson = WriteManifest("hdgltf_notjson", "{\"Plugins\": [");
  const std::string noPlugins = WriteManifest("hdgltf_noplugins", "{\"Stuff\": []}");
  const std::string noLib = WriteManifest("hdgltf_nolib", R"({"Plugins":[{"Type":"library","Name":"x","Info":{"Types":{}}}]})");
  const std::string badPriority = WriteManifest(
      "hdgltf_badprio", R"({"Plugins":[{"Type":"library","Name":"x","LibraryPath":"x.so","Info":{"Types":{"T":{"bases":["SceneDelegatePlugin"],"priority":"high"}}}}]})");
  PluginRegistry reg({notJson, noPlugins, noLib, badPriority});
  const auto errors = reg.GetManifestErrors();
  ASSERT_EQ(errors.size(), 4u);
  EXPECT_EQ(errors[0].file, notJson);
  EXPECT_EQ(errors[1].jsonPointer, "/Plugins");
  EXPECT_EQ(errors[2].jsonPointer, "/Plugins/0/LibraryPath");
  EXPECT_EQ(errors[3].jsonPointer, "/Plugins/0/Info/Types/T/priority");
  EXPECT_TRUE(reg.GetAllTypes().empty());
}

TEST(PluginRegistry, HigherPriorityWinsAndFirstPathWinsForDuplicates) {
  const std::string low = MakePluginDir("low", HDGLTF_TEST_PLUGIN_GOOD_PATH, "LowDelegate", "SceneDelegatePlugin", 1);
  const std::string high = MakePluginDir("high", HDGLTF_TEST_PLUGIN_GOOD_PATH, "HighDelegate", "SceneDelegatePlugin", 50);
  PluginRegistry reg({low, high});
  auto info = reg.FindSceneDelegateForExtension("tst");
  ASSERT_TRUE(info);
  EXPECT_EQ(info->typeName, Token("HighDelegate"));
  const std::string again = MakePluginDir("again", "other.so", "LowDelegate");
  PluginRegistry dup({low, again});
  auto types = dup.GetAllTypes();
  ASSERT_EQ(types.size(), 1u);
  EXPECT_NE(types[0].libraryPath.find(fs::path(HDGLTF_TEST_PLUGIN_GOOD_PATH).filename().string()), std::string::npos);
}

TEST(PluginRegistry, NoPluginsGivesAClearMessage) {
  PluginRegistry reg({"/nonexistent/plugins"});
  auto info = reg.FindSceneDelegateForExtension("glb");
  ASSERT_FALSE(info);
  EXPECT_EQ(info.error().code, ErrorCode::PluginNotFound);
  EXPECT_NE(info.error().message.find("'.glb'"), std::string::npos);
  EXPECT_NE(info.error().message.find("/nonexistent/plugins"), std::string::npos);
  EXPECT_FALSE(reg.FindRenderDelegate());
}

TEST(PluginRegistry, EnvironmentPathComesBeforeTheInstallLocation) {
  ::setenv("HDGLTF_PLUGINPATH", "/first:/second", 1);
  const auto paths = PluginRegistry::DefaultSearchPaths();
  ::unsetenv("HDGLTF_PLUGINPATH");
  ASSERT_GE(paths.size(), 3u);
  EXPECT_EQ(paths[0], "/first");
  EXPECT_EQ(paths[1], "/second");
  EXPECT_EQ(paths.back(), PluginRegistry::GetInstallPluginDirectory());
}
