add_subdirectory(slam)
add_subdirectory(tools)
add_subdirectory(sim)
add_subdirectory(worlds)
