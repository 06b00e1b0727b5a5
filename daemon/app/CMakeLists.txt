# horizon_daemon_app: horizond assembled (config, store, backends, lamp guard,
# sequencer, API, the watch on its lamp guardian) and its service-manager
# notifications (sd_notify).
file(GLOB_RECURSE HORIZON_DAEMON_APP_SOURCES CONFIGURE_DEPENDS src/*.cpp)
add_library(horizon_daemon_app ${HORIZON_DAEMON_APP_SOURCES})
target_include_directories(horizon_daemon_app PUBLIC include)
target_link_libraries(horizon_daemon_app
  PUBLIC horizon_daemon_api horizon_daemon_core horizon_daemon_store horizon_drivers
         horizon_config
  PRIVATE horizon_all_off PkgConfig::SYSTEMD spdlog::spdlog Threads::Threads horizon_warnings)
