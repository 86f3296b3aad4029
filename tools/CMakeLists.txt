add_subdirectory(hilemu)
