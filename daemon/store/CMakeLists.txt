# horizon_daemon_store: the crash-safe session store of horizond (sessions and
# calibration sets under the state directory). Built on the pipeline's io
# module; no drivers, no HTTP.
file(GLOB HORIZON_DAEMON_STORE_SOURCES CONFIGURE_DEPENDS src/*.cpp)
add_library(horizon_daemon_store ${HORIZON_DAEMON_STORE_SOURCES})
target_include_directories(horizon_daemon_store PUBLIC include)
target_link_libraries(horizon_daemon_store
  PUBLIC horizon_pipeline nlohmann_json::nlohmann_json opencv_core
  PRIVATE horizon_json opencv_imgcodecs horizon_warnings)
