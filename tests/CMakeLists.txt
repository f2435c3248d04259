add_subdirectory(slam)
