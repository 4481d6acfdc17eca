# The exact-integral harness (render/gl/exactIntegral.h against rendered spheres), shared by
# `hdgltf bench render --exact` and the tests. CPU and host only: it reaches the GL render
# delegate through the plugin registry, like the command line.
add_library(hdgltf_harness STATIC exactHarness.cpp)
target_include_directories(hdgltf_harness PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(hdgltf_harness PUBLIC hdgltf::schema hdgltf_shadergen PRIVATE hdgltf_host hdgltf_io hdgltf_color hdgltf_scenegen TBB::tbb hdgltf_warnings)
