# Test environment: the project's own scene generator (used by tests and to embed the demo).
add_library(hdgltf_scenegen STATIC sceneGen/gltfWriter.cpp sceneGen/extensionScenes.cpp sceneGen/scaleScene.cpp)
target_include_directories(hdgltf_scenegen PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/sceneGen)
target_link_libraries(hdgltf_scenegen PUBLIC glm::glm nlohmann_json::nlohmann_json PRIVATE hdgltf::schema hdgltf_warnings)

add_executable(hdgltf_scenegen_tool sceneGen/main.cpp)
set_target_properties(hdgltf_scenegen_tool PROPERTIES OUTPUT_NAME hdgltf_scenegen)
target_link_libraries(hdgltf_scenegen_tool PRIVATE hdgltf_scenegen hdgltf_warnings)
# PNG textures are encoded by the image codec plugin, loaded at run time.
add_dependencies(hdgltf_scenegen_tool hdOiio)
