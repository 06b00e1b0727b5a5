# Small pieces every binary shares: logging set-up and the version string.
# The pipeline does not link this (it stays OpenCV + the standard library).
add_library(horizon_common
  src/logging.cpp
  src/version.cpp)
target_include_directories(horizon_common PUBLIC include)
target_link_libraries(horizon_common PUBLIC spdlog::spdlog PRIVATE horizon_warnings)
target_compile_definitions(horizon_common PRIVATE HORIZON_VERSION="${HORIZON_VERSION}")
