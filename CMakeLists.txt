cmake_minimum_required(VERSION 3.25)
project(horizon-capture VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

# Never contract a*b+c into one fused multiply-add: GCC does by default on any
# target that has FMA (aarch64, as on a Raspberry Pi; x86-64-v3), and the
# rounding then differs from the x86-64 baseline's, so the same session would
# give different maps on the bench's Pi and on a lab workstation.
add_compile_options(-ffp-contract=off)

option(HORIZON_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
if(HORIZON_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
endif()
# ThreadSanitizer (the tsan preset: the daemon's and the drivers' tests, which
# are where the threads are). It cannot be combined with the one above.
option(HORIZON_SANITIZE_THREAD "Build with ThreadSanitizer" OFF)
if(HORIZON_SANITIZE_THREAD)
  if(HORIZON_SANITIZE)
    message(FATAL_ERROR "HORIZON_SANITIZE and HORIZON_SANITIZE_THREAD exclude each other")
  endif()
  # -Wno-tsan: Boost.Asio's handler recycling issues std::atomic_thread_fence,
  # which TSan does not model and GCC 12 warns about; TSan then sees the
  # fenced accesses as plain ones, so a report inside asio's recycling
  # allocator is suspect (none has shown up: docs/reliability.md).
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer -Wno-tsan)
  add_link_options(-fsanitize=thread)
endif()

# The libFuzzer targets of tests/fuzz (the `fuzz` preset, tools/dev fuzz):
# every library built with coverage feedback for libFuzzer and under ASan and
# UBSan; only the fuzz executables link libFuzzer's main (-fsanitize=fuzzer).
option(HORIZON_FUZZ "Build the libFuzzer targets of tests/fuzz (clang only)" OFF)
if(HORIZON_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "HORIZON_FUZZ needs clang (libFuzzer): use the fuzz preset")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
endif()

# lld links the test executables, heavy with debug information, about three
# times faster than GNU ld (docs/development.md); tools/dev installs it. The
# build still works with the system linker where it is absent.
find_program(HORIZON_LLD ld.lld)
if(HORIZON_LLD)
  add_link_options(-fuse-ld=lld)
endif()

# Unity batches: a translation unit per few source files, so the heavy headers
# (OpenCV, nlohmann-json, GoogleTest, CLI11) are parsed once per batch. Most of
# CI's time went to building (docs/development.md). -DCMAKE_UNITY_BUILD=OFF
# builds file by file.
if(NOT DEFINED CMAKE_UNITY_BUILD)
  set(CMAKE_UNITY_BUILD ON)
  set(CMAKE_UNITY_BUILD_BATCH_SIZE 8)
endif()

list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")
include(Dependencies)
include(Warnings)

set(HORIZON_VERSION "${PROJECT_VERSION}")

# Dependency directions (DESIGN.md): pipeline and config depend on no other part
# (but json, which depends on nlohmann-json only); drivers on config only;
# daemon and tools on everything below them.
add_subdirectory(json)
add_subdirectory(common)
add_subdirectory(config)
add_subdirectory(pipeline)
add_subdirectory(rig)
add_subdirectory(drivers)
add_subdirectory(daemon)
add_subdirectory(tools)
# How systemd runs horizond: unit, sysusers.d, tmpfiles.d, udev rules (docs/systemd.md).
add_subdirectory(systemd)

include(CTest)
if(BUILD_TESTING)
  add_subdirectory(tests)
endif()
if(HORIZON_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
