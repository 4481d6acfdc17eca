# hdGltf: the glTF 2.0 scene delegate plugin (tinygltf parsing; images decoded by the image
# codec plugin, hdOiio, through the registry).
# Depends on hdgltf::schema only; never on render/.
add_library(hdgltf_gltf_core STATIC
  accessorReader.cpp materialTranslator.cpp imageDecoder.cpp gltfSceneDelegate.cpp gltfTranslation.cpp gltfQueries.cpp gltfEdits.cpp gltfVariants.cpp sandboxedFiles.cpp compression.cpp deform.cpp tangents.cpp prepass.cpp splitLoad.cpp validator.cpp validatorScene.cpp validatorData.cpp validatorGlb.cpp validatorImages.cpp validatorExtensions.cpp validatorLinks.cpp)
target_include_directories(hdgltf_gltf_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(hdgltf_gltf_core PUBLIC hdgltf::schema PRIVATE TinyGLTF::TinyGLTF OpenSSL::Crypto TBB::tbb nlohmann_json::nlohmann_json draco::draco meshoptimizer::meshoptimizer hdgltf_warnings)

hdgltf_add_plugin(NAME hdGltf SOURCES pluginEntry.cpp LINK hdgltf_gltf_core)
