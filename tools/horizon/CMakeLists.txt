# `horizon`, the command-line tool. Each subcommand lives in its own file; the
# daemon's client commands (client_*.cpp) run on horizon_client (client/).
add_subdirectory(client)
file(GLOB HORIZON_CLI_SOURCES CONFIGURE_DEPENDS *.cpp)
add_executable(horizon ${HORIZON_CLI_SOURCES})
target_link_libraries(horizon PRIVATE
  horizon_common horizon_config horizon_pipeline horizon_drivers horizon_tools horizon_client CLI11::CLI11
  horizon_warnings)
install(TARGETS horizon RUNTIME DESTINATION bin)
