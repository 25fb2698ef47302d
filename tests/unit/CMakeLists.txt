add_subdirectory(sim)
add_subdirectory(render)
add_subdirectory(server)
add_subdirectory(cli)
