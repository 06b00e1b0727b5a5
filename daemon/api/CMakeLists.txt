# horizon_daemon_api: horizond's HTTP layer (Boost.Beast over Boost.Asio), its
# request rules, and the routes of docs/api.md over the sequencer and the
# session store.
file(GLOB_RECURSE HORIZON_DAEMON_API_SOURCES CONFIGURE_DEPENDS src/*.cpp)
add_library(horizon_daemon_api ${HORIZON_DAEMON_API_SOURCES})
target_include_directories(horizon_daemon_api PUBLIC include)
target_link_libraries(horizon_daemon_api
  PUBLIC nlohmann_json::nlohmann_json horizon_daemon_core horizon_daemon_store
  PRIVATE Boost::headers horizon_common opencv_imgcodecs spdlog::spdlog Threads::Threads
          horizon_warnings)
# Asio without its deprecated interfaces; Beast's string views are std::string_view.
target_compile_definitions(horizon_daemon_api PRIVATE BOOST_ASIO_NO_DEPRECATED
                                                   BOOST_BEAST_USE_STD_STRING_VIEW)
# Request bodies and stored manifests are parsed with limits (horizon/json).
target_link_libraries(horizon_daemon_api PRIVATE horizon_json)
