add_subdirectory(slam)
add_subdirectory(tools)
