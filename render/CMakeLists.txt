add_subdirectory(gl)
add_subdirectory(io)
add_subdirectory(cli)
