add_subdirectory(sim)
add_subdirectory(render)
add_subdirectory(server)
