# horizon_daemon_core: the daemon's bookkeeping and sequencing logic, testable
# without the HTTP layer or real hardware.
file(GLOB_RECURSE HORIZON_DAEMON_CORE_SOURCES CONFIGURE_DEPENDS src/*.cpp)
add_library(horizon_daemon_core ${HORIZON_DAEMON_CORE_SOURCES})
target_include_directories(horizon_daemon_core PUBLIC include)
target_link_libraries(horizon_daemon_core
  PUBLIC horizon_drivers horizon_pipeline horizon_config horizon_daemon_store
         horizon_rig_session
  PRIVATE horizon_json nlohmann_json::nlohmann_json spdlog::spdlog Threads::Threads horizon_warnings)
# Their file-local helpers share names with a neighbour's: compiled on their own.
set_source_files_properties(src/lamp_capture.cpp src/sequencer_calibration_checks.cpp PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
