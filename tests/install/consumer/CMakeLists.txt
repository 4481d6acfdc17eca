# A downstream project: finds the installed hdgltf package and links the core library.
cmake_minimum_required(VERSION 3.25)
project(hdgltf_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
find_package(hdgltf 0.1 REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE hdgltf::schema)
