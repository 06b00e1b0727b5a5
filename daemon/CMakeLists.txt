# The acquisition daemon's libraries and horizond itself (issue 7).
add_subdirectory(core)
add_subdirectory(api)
# The crash-safe session store (daemon/store/README.md).
add_subdirectory(store)
# horizond assembled, and its sd_notify seam.
add_subdirectory(app)

# horizond serves the API (app/) and has `horizond --all-off` (all_off/) for
# systemd's ExecStopPost, which opens the relays only.
add_executable(horizond main.cpp all_off/all_off.cpp)
target_link_libraries(horizond PRIVATE
  horizon_common horizon_config horizon_drivers horizon_daemon_app CLI11::CLI11
  horizon_warnings)
install(TARGETS horizond RUNTIME DESTINATION bin)
