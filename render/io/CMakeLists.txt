# Image files in and out, through the image codec plugin (hdOiio, OpenImageIO).
add_library(hdgltf_io STATIC imageOutput.cpp imageInput.cpp atomicFile.cpp)
target_include_directories(hdgltf_io PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(hdgltf_io PUBLIC hdgltf::schema PRIVATE hdgltf_warnings)
