# The acquisition daemon's libraries and horizond itself (issue 7).
add_subdirectory(core)
add_subdirectory(api)
# The crash-safe session store (daemon/store/README.md).
add_subdirectory(store)
# Every lamp off from outside the daemon: --all-off and the lamp guardian.
add_subdirectory(all_off)
# horizond assembled, and its sd_notify seam.
add_subdirectory(app)

# horizond serves the API (app/), forks its lamp guardian first and has
# `horizond --all-off` for systemd's ExecStopPost (all_off/).
add_executable(horizond main.cpp)
target_link_libraries(horizond PRIVATE
  horizon_common horizon_config horizon_drivers horizon_all_off horizon_daemon_app CLI11::CLI11
  horizon_warnings)
install(TARGETS horizond RUNTIME DESTINATION bin)
