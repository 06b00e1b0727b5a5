add_subdirectory(horizon)
