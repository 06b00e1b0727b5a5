# horizon_daemon_api: horizond's HTTP layer (cpp-httplib) and its request rules.
file(GLOB_RECURSE HORIZON_DAEMON_API_SOURCES CONFIGURE_DEPENDS src/*.cpp)
add_library(horizon_daemon_api ${HORIZON_DAEMON_API_SOURCES})
target_include_directories(horizon_daemon_api PUBLIC include)
target_link_libraries(horizon_daemon_api
  PUBLIC nlohmann_json::nlohmann_json
  PRIVATE PkgConfig::HTTPLIB spdlog::spdlog Threads::Threads horizon_warnings)
