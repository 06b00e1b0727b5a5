include(GoogleTest)

# The image size of the quality measurements: the standard rig's 1600x1200
# (a smaller one makes the bench's features only a few pixels wide).
set(HORIZON_QUALITY_WIDTH 1600 CACHE STRING "width of the quality tests' images")
set(HORIZON_QUALITY_HEIGHT 1200 CACHE STRING "height of the quality tests' images")

# Test files whose file-local helpers share names with a neighbour's, so they
# are compiled on their own rather than in a unity batch.
set(HORIZON_TESTS_OUTSIDE_UNITY
  drivers/lamp_guard_test.cpp drivers/libcamera_camera_test.cpp
  drivers/usb_hid_board_selection_test.cpp drivers/usb_hid_relay_bank_test.cpp
  drivers/v4l2_camera_test.cpp drivers/v4l2_capture_test.cpp
  pipeline/io/maps_test.cpp pipeline/io/session_errors_test.cpp pipeline/normals_test.cpp
  pipeline/runner_test.cpp pipeline/shadow_passes_test.cpp pipeline/shadows_test.cpp
  quality/horizon_quality_test.cpp quality/normals_quality_test.cpp)
list(TRANSFORM HORIZON_TESTS_OUTSIDE_UNITY PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/)
set_source_files_properties(${HORIZON_TESTS_OUTSIDE_UNITY} PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)

# One test executable per part: every *.cpp in tests/<dir>/ goes into it.
#   horizon_test_suite(NAME DIR [THREADED] [LABEL label] LIBS...)
# The label is "unit" unless given; THREADED makes it "threads", the suites
# the tsan build runs (one label: gtest_discover_tests splits a list).
function(horizon_test_suite name dir)
  cmake_parse_arguments(SUITE "THREADED" "LABEL" "" ${ARGN})
  file(GLOB_RECURSE sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/*.cpp)
  if(NOT sources)
    return()
  endif()
  add_executable(${name} ${sources})
  # Compiled in batches (one translation unit per few test files): GoogleTest,
  # gmock, nlohmann-json and OpenCV are parsed once per batch instead of once
  # per file, which was most of CI's build time (docs/development.md).
  set_target_properties(${name} PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 8)
  target_link_libraries(${name} PRIVATE ${SUITE_UNPARSED_ARGUMENTS} horizon_test_scratch
                                        GTest::gtest GTest::gmock GTest::gtest_main
                                        horizon_warnings)
  target_compile_definitions(${name} PRIVATE
    HORIZON_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    HORIZON_BINARY_DIR="${PROJECT_BINARY_DIR}")
  set(labels unit)
  if(SUITE_LABEL)
    set(labels ${SUITE_LABEL})
  endif()
  if(SUITE_THREADED)
    set(labels threads)
  endif()
  gtest_discover_tests(${name} DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 60
                       PROPERTIES TIMEOUT 600 LABELS "${labels}")
endfunction()

# A scratch folder per test (support/scratch_dir.hpp), for every suite.
add_library(horizon_test_scratch support/scratch_dir.cpp)
target_include_directories(horizon_test_scratch PUBLIC support)
target_link_libraries(horizon_test_scratch PRIVATE horizon_warnings)
# Raw, slow and crowded HTTP clients (support/hostile_client.hpp): the HTTP
# layer's tests, the soak and the siege benchmark attack horizond with them.
add_library(horizon_test_hostile support/hostile_client.cpp)
target_include_directories(horizon_test_hostile PUBLIC support)
target_link_libraries(horizon_test_hostile PUBLIC Threads::Threads PRIVATE horizon_warnings)
# Closed-form test scenes for the pipeline, shared by its tests and benchmarks.
add_library(horizon_test_support support/analytic_bench.cpp)
target_include_directories(horizon_test_support PUBLIC support)
target_link_libraries(horizon_test_support PUBLIC horizon_pipeline horizon_test_scratch
                                           PRIVATE horizon_warnings)

# The drivers' and the daemon's suites are where the threads are (label
# "threads"): the tsan build has these two and nothing after them.
horizon_test_suite(horizon_drivers_tests drivers THREADED horizon_drivers)
# The daemon's logic below the HTTP layer (issue 7); the session store's tests
# are tests/daemon/store_*.cpp.
# horizon_tools: the sequencer's capture is compared with a synthetic session.
horizon_test_suite(horizon_daemon_tests daemon THREADED horizon_daemon_core horizon_daemon_api
                   horizon_daemon_store horizon_daemon_app horizon_all_off horizon_tools
                   PkgConfig::HTTPLIB horizon_test_hostile)
# The all-off's test drives the real GPIO backend over the fake chips.
target_sources(horizon_daemon_tests PRIVATE drivers/fakes/fake_gpio.cpp)
target_include_directories(horizon_daemon_tests PRIVATE drivers)
# The sd_notify and guardian tests run the real horizond.
add_dependencies(horizon_daemon_tests horizond)
target_compile_definitions(horizon_daemon_tests PRIVATE HORIZOND_BINARY="$<TARGET_FILE:horizond>")
if(HORIZON_SANITIZE_THREAD)
  # OpenCV's loops on the calling thread: TSan cannot see TBB's locks.
  target_sources(horizon_drivers_tests PRIVATE support/opencv_serial.cpp)
  target_sources(horizon_daemon_tests PRIVATE support/opencv_serial.cpp)
  target_link_libraries(horizon_drivers_tests PRIVATE opencv_core)
  target_link_libraries(horizon_daemon_tests PRIVATE opencv_core)
  return()
endif()

horizon_test_suite(horizon_common_tests common horizon_common)
target_compile_definitions(horizon_common_tests PRIVATE HORIZON_EXPECTED_VERSION="${PROJECT_VERSION}")
# The bounded JSON parser every file and request goes through (horizon/json).
horizon_test_suite(horizon_json_tests json horizon_json)
horizon_test_suite(horizon_config_tests config horizon_config)
horizon_test_suite(horizon_pipeline_tests pipeline horizon_pipeline horizon_test_support)
if(TARGET horizon_sim)
  horizon_test_suite(horizon_sim_tests sim horizon_sim)
  # The checkerboard test runs OpenCV's detector; the height-image test writes a PNG;
  # the dome rig's test maps config/rig.sim-dome.json (horizon_drivers).
  target_link_libraries(horizon_sim_tests PRIVATE opencv_calib3d opencv_imgcodecs horizon_drivers)
endif()
# The `horizon` client commands against a fake horizond on loopback (horizon/client/).
horizon_test_suite(horizon_client_tests tools horizon_client PkgConfig::HTTPLIB)
# horizond as a process through its HTTP API on the sim bench (issue 7): the
# tests start the built horizond and horizon, so they are built first.
if(TARGET horizond AND TARGET horizon)
  horizon_test_suite(horizon_integration_tests integration LABEL integration horizon_pipeline
                     PkgConfig::HTTPLIB nlohmann_json::nlohmann_json opencv_imgcodecs
                     horizon_test_hostile)
  # A stand-in daemon that dies of std::terminate with its lamp guardian
  # armed, which horizond itself offers no way to cause (guardian_test.cpp).
  add_executable(horizon_guardian_host support/guardian_host.cpp)
  target_link_libraries(horizon_guardian_host PRIVATE horizon_all_off horizon_sim horizon_warnings)
  target_compile_definitions(horizon_integration_tests PRIVATE
    HORIZON_HORIZOND_BINARY="$<TARGET_FILE:horizond>"
    HORIZON_HORIZON_BINARY="$<TARGET_FILE:horizon>"
    HORIZON_GUARDIAN_HOST="$<TARGET_FILE:horizon_guardian_host>")
  add_dependencies(horizon_integration_tests horizond horizon horizon_guardian_host)
endif()
# `horizon eval`'s metrics, lights and report (horizon/tools/evaluation.hpp).
horizon_test_suite(horizon_evaluation_tests evaluation horizon_tools)
# `horizon hw-check`'s capture sequence and verdicts on the sim bench (horizon/tools/hw_check.hpp).
horizon_test_suite(horizon_hw_check_tests hw_check horizon_tools)
# The pipeline measured against the simulated bench's ground truth, at the
# rig's full image size (label "quality"). The asan test preset leaves that
# label out (docs/development.md), so the sanitizer build does not build it.
if(NOT HORIZON_SANITIZE)
  horizon_test_suite(horizon_quality_tests quality LABEL quality horizon_tools)
  target_compile_definitions(horizon_quality_tests PRIVATE
    HORIZON_QUALITY_WIDTH=${HORIZON_QUALITY_WIDTH} HORIZON_QUALITY_HEIGHT=${HORIZON_QUALITY_HEIGHT})
endif()

# Whole-tree checks and command-line tests, run as scripts.
add_test(NAME dependencies_match_find_calls
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/tools/check_dependencies.sh ${PROJECT_SOURCE_DIR})
add_test(NAME dependency_check_catches_drift
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/tools/check_dependencies_selftest.sh ${PROJECT_SOURCE_DIR})
add_test(NAME include_rules
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/tools/check_include_rules.sh ${PROJECT_SOURCE_DIR})
# Each script gets: the horizon binary, the source folder, the horizond binary.
file(GLOB HORIZON_CLI_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.sh)
foreach(script ${HORIZON_CLI_TESTS})
  get_filename_component(test_name ${script} NAME_WE)
  add_test(NAME cli_${test_name}
           COMMAND bash ${script} $<TARGET_FILE:horizon> ${PROJECT_SOURCE_DIR}
                   $<TARGET_FILE:horizond>)
endforeach()

# systemd/: the unit, its user, groups, directories and udev rules (docs/systemd.md).
# Exit 77 means a tool they need (systemd-analyze, root for tmpfiles) is absent.
set(HORIZON_BUILT_HORIZOND "")
if(TARGET horizond)
  set(HORIZON_BUILT_HORIZOND $<TARGET_FILE:horizond>)
endif()
set(systemd_tests ${CMAKE_CURRENT_SOURCE_DIR}/systemd)
add_test(NAME systemd_unit_verify
         COMMAND bash ${systemd_tests}/unit_verify.sh ${PROJECT_SOURCE_DIR} ${HORIZON_BUILT_HORIZOND})
add_test(NAME systemd_unit_security COMMAND bash ${systemd_tests}/unit_security.sh ${PROJECT_SOURCE_DIR})
add_test(NAME systemd_unit_contract COMMAND bash ${systemd_tests}/unit_contract.sh ${PROJECT_SOURCE_DIR})
add_test(NAME systemd_sysusers_tmpfiles
         COMMAND bash ${systemd_tests}/sysusers_tmpfiles.sh ${PROJECT_SOURCE_DIR})
add_test(NAME systemd_udev_rules COMMAND bash ${systemd_tests}/udev_rules.sh ${PROJECT_SOURCE_DIR})
add_test(NAME systemd_install COMMAND bash ${systemd_tests}/install.sh ${CMAKE_COMMAND} ${PROJECT_BINARY_DIR})
set_tests_properties(systemd_unit_verify systemd_unit_security systemd_unit_contract
                     systemd_sysusers_tmpfiles systemd_udev_rules systemd_install
                     PROPERTIES LABELS systemd SKIP_RETURN_CODE 77 TIMEOUT 120)

# Benchmarks are timed by hand on the default build; under the sanitizers
# their figures mean nothing, so that build skips them (it is CI's longest step).
if(NOT HORIZON_SANITIZE)
  add_subdirectory(bench)
endif()
