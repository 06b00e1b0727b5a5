# horizon_tools: what the offline commands share and tests reuse (synthetic
# sessions on the simulated bench, with their ground truth).
file(GLOB HORIZON_TOOLS_SOURCES CONFIGURE_DEPENDS src/*.cpp)
add_library(horizon_tools ${HORIZON_TOOLS_SOURCES})
target_include_directories(horizon_tools PUBLIC include)
target_link_libraries(horizon_tools
  PUBLIC horizon_config horizon_drivers horizon_pipeline horizon_sim horizon_rig_session
  PRIVATE opencv_imgcodecs spdlog::spdlog horizon_warnings)
# Their file-local helpers share names with a neighbour's: compiled on their own.
set_source_files_properties(src/hw_check_table.cpp src/hw_check_verdicts.cpp PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
