# hdgltf::schema — the core library: no GL and no glTF inside.
set(gen_dir ${CMAKE_CURRENT_BINARY_DIR}/generated)
file(GLOB nodedef_files CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/nodedefs/*.json)
add_custom_command(
  OUTPUT ${gen_dir}/hdgltf/schema/tokens.h ${gen_dir}/tokens.cpp
  COMMAND ${CMAKE_COMMAND} -DTOKENS_JSON=${CMAKE_CURRENT_SOURCE_DIR}/tokens.json
          -DNODEDEFS_DIR=${CMAKE_CURRENT_SOURCE_DIR}/nodedefs
          -DOUT_HEADER=${gen_dir}/hdgltf/schema/tokens.h -DOUT_SOURCE=${gen_dir}/tokens.cpp
          -P ${PROJECT_SOURCE_DIR}/cmake/GenerateTokens.cmake
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tokens.json ${nodedef_files} ${PROJECT_SOURCE_DIR}/cmake/GenerateTokens.cmake
  COMMENT "Generating token tables from JSON definitions")

add_library(hdgltf_schema SHARED
  src/result.cpp src/token.cpp src/primPath.cpp src/value.cpp src/meshTopology.cpp
  src/nodeRegistry.cpp src/changeTracker.cpp src/prim.cpp src/sceneDelegate.cpp
  src/renderDelegate.cpp src/renderIndex.cpp src/engine.cpp src/camera.cpp src/aov.cpp
  src/pluginRegistry.cpp src/imageCache.cpp src/imageCodec.cpp
  ${gen_dir}/tokens.cpp ${gen_dir}/hdgltf/schema/tokens.h)
add_library(hdgltf::schema ALIAS hdgltf_schema)
set_target_properties(hdgltf_schema PROPERTIES OUTPUT_NAME hdgltf_schema EXPORT_NAME schema
  VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR})
target_include_directories(hdgltf_schema PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<BUILD_INTERFACE:${gen_dir}>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_definitions(hdgltf_schema PRIVATE
  HDGLTF_NODEDEFS_BUILD_DIR="${CMAKE_CURRENT_SOURCE_DIR}/nodedefs"
  HDGLTF_NODEDEFS_INSTALL_SUBDIR="../${CMAKE_INSTALL_DATADIR}/hdgltf/nodedefs"
  HDGLTF_PLUGIN_SUBDIR_FROM_LIB="hdgltf/plugins")
target_link_libraries(hdgltf_schema PUBLIC glm::glm PRIVATE hdgltf_warnings nlohmann_json::nlohmann_json TBB::tbb ${CMAKE_DL_LIBS})

install(TARGETS hdgltf_schema EXPORT hdgltfTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/hdgltf DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(FILES ${gen_dir}/hdgltf/schema/tokens.h DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/hdgltf/schema)
install(FILES ${nodedef_files} DESTINATION ${CMAKE_INSTALL_DATADIR}/hdgltf/nodedefs)
