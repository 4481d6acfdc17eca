cmake_minimum_required(VERSION 3.25)
project(hdgltf VERSION 0.1.0 LANGUAGES CXX)

# hdgltf: a Hydra-style glTF 2.0 pipeline. Layout and dependency rules:
#   schema/  core library, depends on nothing of ours (no GL, no glTF)
#   plugin/  scene delegate plugins, depend on schema/ only
#   render/  render delegates, image output and the CLI host, depend on schema/ only
# plugin/ and render/ never include each other; target links below enforce it.

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_CXX_VISIBILITY_PRESET hidden)
set(CMAKE_VISIBILITY_INLINES_HIDDEN ON)

# Warnings are errors in CI (CI=true in the environment) and a courtesy elsewhere.
if(DEFINED ENV{CI} AND "$ENV{CI}" STREQUAL "true")
  set(_hdgltf_werror_default ON)
else()
  set(_hdgltf_werror_default OFF)
endif()
option(HDGLTF_WARNINGS_AS_ERRORS "Treat compiler warnings as errors" ${_hdgltf_werror_default})
option(HDGLTF_BUILD_TESTS "Build the test suite" ON)
option(HDGLTF_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(HDGLTF_FUZZ "Build the libFuzzer targets (clang only; tests/fuzz)" OFF)

include(GNUInstallDirs)
# Build tree mirrors the install tree, so plugins are found the same way in both.
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/${CMAKE_INSTALL_BINDIR})
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/${CMAKE_INSTALL_LIBDIR})
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/${CMAKE_INSTALL_LIBDIR})
set(HDGLTF_PLUGIN_SUBDIR ${CMAKE_INSTALL_LIBDIR}/hdgltf/plugins)
set(HDGLTF_PLUGIN_BUILD_DIR ${PROJECT_BINARY_DIR}/${HDGLTF_PLUGIN_SUBDIR})
set(CMAKE_INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR};$ORIGIN/../../..")

add_library(hdgltf_warnings INTERFACE)
target_compile_options(hdgltf_warnings INTERFACE -Wall -Wextra -Wpedantic
  $<$<CXX_COMPILER_ID:GNU>:-Wshadow=local> $<$<BOOL:${HDGLTF_WARNINGS_AS_ERRORS}>:-Werror>)
if(HDGLTF_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "HDGLTF_FUZZ needs clang (libFuzzer): -DCMAKE_CXX_COMPILER=clang++")
  endif()
  # Coverage instrumentation and sanitizers everywhere; only the fuzz target links libFuzzer.
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()
if(HDGLTF_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

# Third-party dependencies: Debian 12 packages only (testenv/setup.sh installs them).
find_package(PkgConfig REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(glm REQUIRED)
find_package(TBB REQUIRED)
find_package(TinyGLTF REQUIRED)
find_package(draco REQUIRED)          # KHR_draco_mesh_compression (libdraco-dev)
find_package(meshoptimizer REQUIRED)  # EXT_meshopt_compression (libmeshoptimizer-dev)
# Debian's OpenImageIOConfig.cmake points at /usr/include/opencv4 (absent without OpenCV's
# headers); its pkg-config file is self-contained.
pkg_check_modules(OIIO REQUIRED IMPORTED_TARGET OpenImageIO)
# Debian installs OpenColorIOConfig.cmake straight into /usr/share/cmake, off CMake's search
# layout; pkg-config finds it reliably.
pkg_check_modules(OCIO REQUIRED IMPORTED_TARGET OpenColorIO)
# Debian's OpenSubdivTargets.cmake lists static libraries the package does not ship, so
# find_package(OpenSubdiv) fails; locate the shared CPU library directly.
find_path(OSD_INCLUDE_DIR opensubdiv/far/topologyRefiner.h REQUIRED)
find_library(OSD_CPU_LIBRARY NAMES osdCPU REQUIRED)
add_library(hdgltf_osd INTERFACE)
target_include_directories(hdgltf_osd SYSTEM INTERFACE ${OSD_INCLUDE_DIR})
target_link_libraries(hdgltf_osd INTERFACE ${OSD_CPU_LIBRARY})
find_package(CLI11 REQUIRED)
find_package(OpenSSL REQUIRED COMPONENTS Crypto)  # SHA-256 of batch outputs (libssl-dev)
pkg_check_modules(EPOXY REQUIRED IMPORTED_TARGET epoxy)
pkg_check_modules(EGL REQUIRED IMPORTED_TARGET egl)
# Python module: Debian's interpreter (/usr/bin/python3, with python3-numpy), never a pyenv
# shim that may come first on PATH.
option(HDGLTF_PYTHON "Build the hdgltf Python module (pybind11)" ON)
if(HDGLTF_PYTHON)
  if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
    set(Python_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Python interpreter for the hdgltf module")
  endif()
  set(PYBIND11_FINDPYTHON ON)
  find_package(pybind11 CONFIG REQUIRED)
endif()

include(cmake/HdgltfPlugin.cmake)

add_subdirectory(schema)
add_subdirectory(testenv)
add_subdirectory(plugin)
add_subdirectory(render)

if(HDGLTF_FUZZ)
  add_subdirectory(tests/fuzz)
endif()

if(HDGLTF_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()

# Exported CMake package: find_package(hdgltf) gives hdgltf::schema.
include(CMakePackageConfigHelpers)
install(EXPORT hdgltfTargets NAMESPACE hdgltf:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/hdgltf)
configure_package_config_file(cmake/hdgltfConfig.cmake.in
  ${PROJECT_BINARY_DIR}/hdgltfConfig.cmake INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/hdgltf)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/hdgltfConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/hdgltfConfig.cmake ${PROJECT_BINARY_DIR}/hdgltfConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/hdgltf)
