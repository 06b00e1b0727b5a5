# The acquisition daemon's libraries and horizond itself (issue 7).
add_subdirectory(core)
add_subdirectory(api)
# The crash-safe session store (daemon/store/README.md).
add_subdirectory(store)
