# horizon_all_off: every lamp off from outside a running horizond: the
# `horizond --all-off` mode (systemd's ExecStopPost) and the lamp guardian
# process that outlives the daemon. They open the relays only.
file(GLOB HORIZON_ALL_OFF_SOURCES CONFIGURE_DEPENDS src/*.cpp)
add_library(horizon_all_off ${HORIZON_ALL_OFF_SOURCES})
target_include_directories(horizon_all_off PUBLIC include)
target_link_libraries(horizon_all_off
  PUBLIC horizon_config horizon_drivers
  PRIVATE horizon_warnings)
