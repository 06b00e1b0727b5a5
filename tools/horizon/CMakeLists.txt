# `horizon`, the command-line tool. Each subcommand lives in its own file; the
# daemon's client commands (client_*.cpp) run on horizon_client (client/).
add_subdirectory(client)
file(GLOB HORIZON_CLI_SOURCES CONFIGURE_DEPENDS *.cpp)
add_executable(horizon ${HORIZON_CLI_SOURCES})
target_link_libraries(horizon PRIVATE
  horizon_common horizon_config horizon_pipeline horizon_drivers horizon_tools horizon_client CLI11::CLI11
  horizon_warnings)
install(TARGETS horizon RUNTIME DESTINATION bin)
# `--rig dome`: config/rig.sim-dome.json compiled in, so the installed tool
# has the same dome as the file (one source of truth).
file(READ ${PROJECT_SOURCE_DIR}/config/rig.sim-dome.json HORIZON_SIM_DOME_RIG)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS
             ${PROJECT_SOURCE_DIR}/config/rig.sim-dome.json)
configure_file(sim_rigs.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/generated/sim_rigs.hpp @ONLY)
target_include_directories(horizon PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
