# Drivers never depend on pipeline/ or daemon/.
add_subdirectory(sim)

file(GLOB_RECURSE HORIZON_DRIVERS_SOURCES CONFIGURE_DEPENDS src/*.cpp)
add_library(horizon_drivers ${HORIZON_DRIVERS_SOURCES})
target_include_directories(horizon_drivers PUBLIC include)
target_link_libraries(horizon_drivers
  PUBLIC horizon_config opencv_core
  PRIVATE spdlog::spdlog Threads::Threads horizon_warnings)
