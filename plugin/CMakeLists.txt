add_subdirectory(gltf)
add_subdirectory(oiio)
