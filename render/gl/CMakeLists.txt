# hdGl: the OpenGL render delegate plugin (EGL headless context, libepoxy for GL entry points).
# Depends on hdgltf::schema only; never on plugin/.
# Network -> GLSL and program keys: CPU only (no GL), also used by `hdgltf info`.
add_library(hdgltf_shadergen STATIC shaderGen.cpp lightingGlsl.cpp shadeGlsl.cpp environmentGlsl.cpp referenceGlsl.cpp transmissionGlsl.cpp volumeTraceGlsl.cpp traceMesh.cpp programKeys.cpp ibl.cpp sheen.cpp textureLevels.cpp exactIntegral.cpp environmentCube.cpp)
target_include_directories(hdgltf_shadergen PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(hdgltf_shadergen PUBLIC hdgltf::schema PRIVATE TBB::tbb hdgltf_warnings)

# The default-size BRDF table, computed at build time (makeBrdfLut.cpp).
add_executable(hdgltf_make_brdf_lut makeBrdfLut.cpp)
target_link_libraries(hdgltf_make_brdf_lut PRIVATE hdgltf_shadergen hdgltf_warnings)
set(brdf_lut_inc ${CMAKE_CURRENT_BINARY_DIR}/generated/brdfLutBaked.inc)
add_custom_command(OUTPUT ${brdf_lut_inc}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${CMAKE_CURRENT_BINARY_DIR}/generated
  COMMAND hdgltf_make_brdf_lut ${brdf_lut_inc} 64  # EnvironmentSettings::lutSize, the --lut-size default
  DEPENDS hdgltf_make_brdf_lut
  COMMENT "Generating the default-size split-sum BRDF table")

add_library(hdgltf_gl_core STATIC eglContext.cpp glRenderDelegate.cpp glPrims.cpp glEnvironmentBinding.cpp glRenderPass.cpp glReferenceFrames.cpp glSampleFrames.cpp glTransmission.cpp glVolumeTrace.cpp glGeometry.cpp glBatches.cpp glRedraw.cpp glDisplayTransform.cpp glShader.cpp environment.cpp ${brdf_lut_inc})
target_include_directories(hdgltf_gl_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(hdgltf_gl_core PUBLIC hdgltf::schema hdgltf_shadergen hdgltf_color hdgltf_osd_core PkgConfig::EPOXY PRIVATE hdgltf_io TBB::tbb hdgltf_warnings)

hdgltf_add_plugin(NAME hdGl SOURCES pluginEntry.cpp LINK hdgltf_gl_core)
