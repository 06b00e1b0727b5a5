# Project code is built with warnings as errors; third-party headers come in
# through imported targets, which CMake treats as system includes.
add_library(horizon_warnings INTERFACE)
target_compile_options(horizon_warnings INTERFACE
  -Wall -Wextra -Wpedantic -Werror -Wshadow -Wnon-virtual-dtor -Wold-style-cast
  -Woverloaded-virtual -Wimplicit-fallthrough)
