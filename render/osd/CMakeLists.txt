# OpenSubdiv refinement (CPU, Far): uniform refinement, stencils, limit normals.
add_library(hdgltf_osd_core STATIC subdivision.cpp)
target_include_directories(hdgltf_osd_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(hdgltf_osd_core PUBLIC hdgltf::schema PRIVATE hdgltf_osd hdgltf_warnings)
