# hdgltf_add_plugin(NAME <name> SOURCES <files...> LINK <targets...>)
# Builds a plugin module <name>.so into <build>/<libdir>/hdgltf/plugins/<name>/, configures its
# plugInfo.json from plugInfo.json.in (@HDGLTF_PLUGIN_LIBRARY@), and installs both there.
function(hdgltf_add_plugin)
  cmake_parse_arguments(P "" "NAME" "SOURCES;LINK" ${ARGN})
  add_library(${P_NAME} MODULE ${P_SOURCES})
  target_link_libraries(${P_NAME} PRIVATE ${P_LINK} hdgltf_warnings)
  set_target_properties(${P_NAME} PROPERTIES PREFIX "" LIBRARY_OUTPUT_DIRECTORY ${HDGLTF_PLUGIN_BUILD_DIR}/${P_NAME}
    INSTALL_RPATH "$ORIGIN/../../..")
  set(HDGLTF_PLUGIN_LIBRARY "${P_NAME}.so")
  configure_file(${CMAKE_CURRENT_SOURCE_DIR}/plugInfo.json.in ${HDGLTF_PLUGIN_BUILD_DIR}/${P_NAME}/plugInfo.json @ONLY)
  install(TARGETS ${P_NAME} LIBRARY DESTINATION ${HDGLTF_PLUGIN_SUBDIR}/${P_NAME})
  install(FILES ${HDGLTF_PLUGIN_BUILD_DIR}/${P_NAME}/plugInfo.json DESTINATION ${HDGLTF_PLUGIN_SUBDIR}/${P_NAME})
endfunction()
