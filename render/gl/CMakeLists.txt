# hdGl: the OpenGL render delegate plugin (EGL headless context, libepoxy for GL entry points).
# Depends on hdgltf::schema only; never on plugin/.
add_library(hdgltf_gl_core STATIC shaderGen.cpp eglContext.cpp glRenderDelegate.cpp glRenderPass.cpp glDisplayTransform.cpp glShader.cpp)
target_include_directories(hdgltf_gl_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(hdgltf_gl_core PUBLIC hdgltf::schema hdgltf_color hdgltf_osd_core PkgConfig::EPOXY PRIVATE hdgltf_warnings)

add_library(hdGl MODULE pluginEntry.cpp)
target_link_libraries(hdGl PRIVATE hdgltf_gl_core hdgltf_warnings)
set_target_properties(hdGl PROPERTIES PREFIX "" LIBRARY_OUTPUT_DIRECTORY ${HDGLTF_PLUGIN_BUILD_DIR}/hdGl
  INSTALL_RPATH "$ORIGIN/../../..")
set(HDGLTF_PLUGIN_LIBRARY "hdGl.so")
configure_file(plugInfo.json.in ${HDGLTF_PLUGIN_BUILD_DIR}/hdGl/plugInfo.json @ONLY)
install(TARGETS hdGl LIBRARY DESTINATION ${HDGLTF_PLUGIN_SUBDIR}/hdGl)
install(FILES ${HDGLTF_PLUGIN_BUILD_DIR}/hdGl/plugInfo.json DESTINATION ${HDGLTF_PLUGIN_SUBDIR}/hdGl)
