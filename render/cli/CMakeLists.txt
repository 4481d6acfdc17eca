# The hdgltf command-line host. It links the core library and image output only; the glTF
# scene delegate and the GL render delegate are reached through the plugin registry.
set(demo_glb ${CMAKE_CURRENT_BINARY_DIR}/demo.glb)
set(demo_cpp ${CMAKE_CURRENT_BINARY_DIR}/demoScene.cpp)
add_custom_command(OUTPUT ${demo_glb}
  COMMAND hdgltf_scenegen_tool demo ${demo_glb}
  DEPENDS hdgltf_scenegen_tool COMMENT "Generating the embedded demo scene")
add_custom_command(OUTPUT ${demo_cpp}
  COMMAND ${CMAKE_COMMAND} -DINPUT=${demo_glb} -DOUTPUT=${demo_cpp} -DSYMBOL=kHdgltfDemoScene
          -P ${PROJECT_SOURCE_DIR}/cmake/EmbedFile.cmake
  DEPENDS ${demo_glb} ${PROJECT_SOURCE_DIR}/cmake/EmbedFile.cmake COMMENT "Embedding the demo scene")

add_library(hdgltf_host STATIC host.cpp renderJob.cpp renderMetrics.cpp)
target_include_directories(hdgltf_host PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(hdgltf_host PUBLIC hdgltf::schema PRIVATE hdgltf_color hdgltf_io hdgltf_warnings)

# Conversion to USD ASCII / MaterialX / JSON (used by the CLI, the Python module and tests).
add_library(hdgltf_convert STATIC convert.cpp convertText.cpp usdaWriter.cpp batch.cpp)
target_include_directories(hdgltf_convert PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(hdgltf_convert PUBLIC hdgltf::schema PRIVATE hdgltf_io nlohmann_json::nlohmann_json hdgltf_warnings)

# Batch jobs: the manifest, sharding, resumption, reports (the CLI's batch command, tests).
add_library(hdgltf_batch STATIC batchCommand.cpp manifest.cpp digest.cpp)
target_include_directories(hdgltf_batch PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(hdgltf_batch PUBLIC hdgltf::schema hdgltf_host nlohmann_json::nlohmann_json
  PRIVATE hdgltf_convert hdgltf_io OpenSSL::Crypto hdgltf_warnings)
target_compile_definitions(hdgltf_batch PRIVATE HDGLTF_VERSION_STRING="hdgltf ${PROJECT_VERSION}")

# The program: bin/hdgltf-core. Users run bin/hdgltf, a launcher that sets one glibc malloc
# tunable (transparent huge pages) before the program's libraries load (launcher.cpp).
add_executable(hdgltf_core main.cpp validateCommand.cpp batchBench.cpp bench.cpp loadBench.cpp renderBench.cpp exactBench.cpp scaleBench.cpp inspect.cpp ${demo_cpp})
set_target_properties(hdgltf_core PROPERTIES OUTPUT_NAME hdgltf-core)
target_link_libraries(hdgltf_core PRIVATE hdgltf_batch hdgltf_convert hdgltf_harness hdgltf_host hdgltf_io hdgltf_osd_core hdgltf_shadergen hdgltf_scenegen CLI11::CLI11 nlohmann_json::nlohmann_json TBB::tbb hdgltf_warnings)
add_dependencies(hdgltf_core hdGltf hdGl hdOiio)

add_executable(hdgltf launcher.cpp)
target_link_libraries(hdgltf PRIVATE hdgltf_warnings)
add_dependencies(hdgltf hdgltf_core)
install(TARGETS hdgltf hdgltf_core RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
