# horizon_client: how the `horizon` commands talk to horizond (docs/api.md):
# the daemon's address and token, JSON requests, the event stream, following a
# job to its end, and the status tables. A library so that tests/tools can run
# it against a fake daemon without a terminal.
file(GLOB HORIZON_CLIENT_SOURCES CONFIGURE_DEPENDS src/*.cpp)
add_library(horizon_client ${HORIZON_CLIENT_SOURCES})
target_include_directories(horizon_client PUBLIC include)
target_link_libraries(horizon_client
  PUBLIC nlohmann_json::nlohmann_json
  PRIVATE horizon_json PkgConfig::HTTPLIB Threads::Threads horizon_warnings)
