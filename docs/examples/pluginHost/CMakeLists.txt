# Builds against an installed hdgltf: cmake -S . -B build -DCMAKE_PREFIX_PATH=<prefix>
cmake_minimum_required(VERSION 3.25)
project(hdgltf_plugin_host LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
find_package(hdgltf 0.1 REQUIRED)
add_executable(plugin_host main.cpp)
target_link_libraries(plugin_host PRIVATE hdgltf::schema)
