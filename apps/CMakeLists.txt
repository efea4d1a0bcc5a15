add_subdirectory(earol)
