# Drivers never depend on pipeline/ or daemon/.

# The hardware interfaces (RelayBank, Camera, HardwareFault), header-only, so the
# simulated bench can implement them without depending on the real backends.
add_library(horizon_driver_api INTERFACE)
target_include_directories(horizon_driver_api INTERFACE include)
target_link_libraries(horizon_driver_api INTERFACE opencv_core)

add_subdirectory(sim)

# The backends and the registry that builds them from the rig config.
file(GLOB_RECURSE HORIZON_DRIVERS_SOURCES CONFIGURE_DEPENDS src/*.cpp)
add_library(horizon_drivers ${HORIZON_DRIVERS_SOURCES})
target_link_libraries(horizon_drivers
  PUBLIC horizon_driver_api horizon_config
  PRIVATE spdlog::spdlog Threads::Threads horizon_warnings
          PkgConfig::GPIOD PkgConfig::LIBUSB PkgConfig::LIBCAMERA opencv_imgcodecs)
# The GPIO backend compiles against the libgpiod API of the installed major version.
target_compile_definitions(horizon_drivers PRIVATE HORIZON_GPIOD_MAJOR=${HORIZON_GPIOD_MAJOR})
if(TARGET horizon_sim)
  target_link_libraries(horizon_drivers PUBLIC horizon_sim)
endif()
