# The `hdgltf` Python module. Built into <build>/lib/python and installed to
# <prefix>/lib/python3/dist-packages, beside the schema library it links, so the plugin
# registry finds <libdir>/hdgltf/plugins as it does for the CLI.
pybind11_add_module(hdgltf_python MODULE hdgltfModule.cpp)
set_target_properties(hdgltf_python PROPERTIES OUTPUT_NAME hdgltf
  LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/${CMAKE_INSTALL_LIBDIR}/python
  INSTALL_RPATH "$ORIGIN/../..")
target_link_libraries(hdgltf_python PRIVATE hdgltf_convert hdgltf_host hdgltf_io hdgltf_scenegen hdgltf::schema hdgltf_warnings)
add_dependencies(hdgltf_python hdGltf hdGl hdOiio)
install(TARGETS hdgltf_python LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}/python3/dist-packages)
