# Color management: OpenColorIO config loading, CPU processors, GPU shader extraction, and
# the shipped config (config/config.ocio + a PBR Neutral LUT generated at build time).
set(ocio_out ${PROJECT_BINARY_DIR}/${CMAKE_INSTALL_DATADIR}/hdgltf/ocio)
add_executable(hdgltf_make_luts makePbrNeutralLut.cpp)
target_link_libraries(hdgltf_make_luts PRIVATE PkgConfig::OCIO hdgltf_warnings)
add_custom_command(OUTPUT ${ocio_out}/pbr_neutral.spi3d ${ocio_out}/config.ocio
  COMMAND ${CMAKE_COMMAND} -E make_directory ${ocio_out}
  COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_CURRENT_SOURCE_DIR}/config/config.ocio ${ocio_out}/config.ocio
  COMMAND hdgltf_make_luts ${ocio_out} 65
  DEPENDS hdgltf_make_luts ${CMAKE_CURRENT_SOURCE_DIR}/config/config.ocio
  COMMENT "Generating the shipped OCIO config and its PBR Neutral LUT")
add_custom_target(hdgltf_ocio_config ALL DEPENDS ${ocio_out}/pbr_neutral.spi3d ${ocio_out}/config.ocio)

add_library(hdgltf_color STATIC colorConfig.cpp)
target_include_directories(hdgltf_color PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(hdgltf_color PUBLIC hdgltf::schema PRIVATE PkgConfig::OCIO ${CMAKE_DL_LIBS} hdgltf_warnings)
target_compile_definitions(hdgltf_color PRIVATE HDGLTF_OCIO_BUILD_CONFIG="${ocio_out}/config.ocio")
add_dependencies(hdgltf_color hdgltf_ocio_config)
install(FILES ${ocio_out}/config.ocio ${ocio_out}/pbr_neutral.spi3d DESTINATION ${CMAKE_INSTALL_DATADIR}/hdgltf/ocio)
