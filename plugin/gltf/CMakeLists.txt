# hdGltf: the glTF 2.0 scene delegate plugin (tinygltf parsing, OpenImageIO decoding).
# Depends on hdgltf::schema only; never on render/.
add_library(hdgltf_gltf_core STATIC
  accessorReader.cpp materialTranslator.cpp imageDecoder.cpp gltfSceneDelegate.cpp)
target_include_directories(hdgltf_gltf_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(hdgltf_gltf_core PUBLIC hdgltf::schema PRIVATE TinyGLTF::TinyGLTF PkgConfig::OIIO TBB::tbb hdgltf_warnings)

add_library(hdGltf MODULE pluginEntry.cpp)
target_link_libraries(hdGltf PRIVATE hdgltf_gltf_core hdgltf_warnings)
set_target_properties(hdGltf PROPERTIES PREFIX "" LIBRARY_OUTPUT_DIRECTORY ${HDGLTF_PLUGIN_BUILD_DIR}/hdGltf
  INSTALL_RPATH "$ORIGIN/../../..")
set(HDGLTF_PLUGIN_LIBRARY "hdGltf.so")
configure_file(plugInfo.json.in ${HDGLTF_PLUGIN_BUILD_DIR}/hdGltf/plugInfo.json @ONLY)
install(TARGETS hdGltf LIBRARY DESTINATION ${HDGLTF_PLUGIN_SUBDIR}/hdGltf)
install(FILES ${HDGLTF_PLUGIN_BUILD_DIR}/hdGltf/plugInfo.json DESTINATION ${HDGLTF_PLUGIN_SUBDIR}/hdGltf)
