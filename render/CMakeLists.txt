add_subdirectory(color)
add_subdirectory(gl)
add_subdirectory(io)
add_subdirectory(cli)
