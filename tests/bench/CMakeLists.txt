# Google Benchmarks: built with the tests, run by hand (docs/performance.md),
# never timed inside the test suite.
file(GLOB HORIZON_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
foreach(source ${HORIZON_BENCH_SOURCES})
  get_filename_component(bench_name ${source} NAME_WE)
  add_executable(${bench_name} ${source})
  target_link_libraries(${bench_name} PRIVATE horizon_pipeline horizon_test_support horizon_config
                                              horizon_drivers horizon_tools
                                              benchmark::benchmark horizon_warnings)
  if(TARGET horizon_sim)
    target_link_libraries(${bench_name} PRIVATE horizon_sim)
  endif()
  # A command that attacks a running horizond (docs/reliability.md).
  if(bench_name STREQUAL "http_siege")
    target_link_libraries(${bench_name} PRIVATE horizon_test_hostile)
  endif()
  # The daemon's session store alone.
  if(bench_name STREQUAL "store_listing_bench")
    target_link_libraries(${bench_name} PRIVATE horizon_daemon_store)
  endif()
  # The daemon's capture chain (sequencer, store) on the sim bench.
  if(bench_name STREQUAL "capture_bench")
    target_link_libraries(${bench_name} PRIVATE horizon_daemon_core horizon_daemon_store
                                                spdlog::spdlog)
  endif()
endforeach()
