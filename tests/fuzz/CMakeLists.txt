# libFuzzer target over the glTF loader (configure with clang and -DHDGLTF_FUZZ=ON).
add_executable(hdgltf_fuzz_loader gltfLoaderFuzzer.cpp)
target_include_directories(hdgltf_fuzz_loader PRIVATE ${PROJECT_SOURCE_DIR}/render/cli)
target_link_libraries(hdgltf_fuzz_loader PRIVATE hdgltf_gltf_core hdgltf::schema)
target_link_options(hdgltf_fuzz_loader PRIVATE -fsanitize=fuzzer)
add_dependencies(hdgltf_fuzz_loader hdOiio)  # images decode through the codec plugin
