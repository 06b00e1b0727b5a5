# Every third-party library the project builds against. The Debian packages that
# provide them are listed in tools/dependencies.txt (tools/dev installs from it);
# tests/tools/check_dependencies.sh keeps the two lists in step.

find_package(PkgConfig REQUIRED)
include(CheckIncludeFileCXX)

find_package(OpenCV 4.5 REQUIRED COMPONENTS core imgproc imgcodecs calib3d)
find_package(spdlog REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(OpenSSL REQUIRED COMPONENTS Crypto)
find_package(CLI11 REQUIRED)
find_package(GTest REQUIRED)
find_package(benchmark REQUIRED)
find_package(Threads REQUIRED)
# Boost.Beast and Boost.Asio (header-only): horizond's HTTP server (daemon/api).
find_package(Boost 1.74 REQUIRED)

# libgpiodcxx.pc does not pull in -lgpiod, so both modules are named.
pkg_check_modules(GPIOD REQUIRED IMPORTED_TARGET libgpiodcxx libgpiod)
pkg_check_modules(LIBUSB REQUIRED IMPORTED_TARGET libusb-1.0)
pkg_check_modules(LIBCAMERA REQUIRED IMPORTED_TARGET libcamera)
pkg_check_modules(SYSTEMD REQUIRED IMPORTED_TARGET libsystemd)
# Debian ships cpp-httplib as a compiled library, not header-only.
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)

# libFuzzer's runtime comes with clang's compiler-rt (libclang-rt-14-dev), which
# also ships this header in clang's own include directory: found, so is the
# runtime. Only the fuzz build (clang) looks.
if(HORIZON_FUZZ)
  check_include_file_cxx("fuzzer/FuzzedDataProvider.h" HAVE_LIBFUZZER)
  if(NOT HAVE_LIBFUZZER)
    message(FATAL_ERROR "libFuzzer not found: install clang and libclang-rt-14-dev (tools/dev does)")
  endif()
endif()

# V4L2 is used through raw ioctls on the kernel's UAPI header.
check_include_file_cxx("linux/videodev2.h" HAVE_LINUX_VIDEODEV2_H)
if(NOT HAVE_LINUX_VIDEODEV2_H)
  message(FATAL_ERROR "linux/videodev2.h not found: install linux-libc-dev (tools/dev does)")
endif()

# The libgpiod major version selects the GPIO backend's API (1.x: line_request; 2.x: prepare_request).
string(REGEX MATCH "^[0-9]+" HORIZON_GPIOD_MAJOR "${GPIOD_libgpiodcxx_VERSION}")
if(NOT HORIZON_GPIOD_MAJOR)
  string(REGEX MATCH "^[0-9]+" HORIZON_GPIOD_MAJOR "${GPIOD_VERSION}")
endif()
message(STATUS "libgpiod major version: ${HORIZON_GPIOD_MAJOR}")
