# libFuzzer targets (issue 14, "Fuzzing"): each feeds libFuzzer's inputs to one
# real loader, which must refuse bad input with its documented error, never
# crash, hang, leak or trip ASan or UBSan. Built by the fuzz preset only
# (HORIZON_FUZZ); run with tools/dev fuzz [TARGET] [SECONDS] (docs/development.md).
#
# horizon_fuzz_target(NAME LIBS...): NAME/fuzz_NAME.cpp linked with LIBS into
# fuzz_NAME, with NAME/corpus/ its seeds and NAME/NAME.dict its dictionary.
# A new target is a folder and one line below.
function(horizon_fuzz_target name)
  add_executable(fuzz_${name} ${name}/fuzz_${name}.cpp)
  target_link_libraries(fuzz_${name} PRIVATE ${ARGN} horizon_warnings)
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
endfunction()

horizon_fuzz_target(rig_config horizon_config)
horizon_fuzz_target(session_json horizon_pipeline_io)
horizon_fuzz_target(maps_json horizon_pipeline_io)
horizon_fuzz_target(scene_json horizon_sim)
horizon_fuzz_target(http horizon_daemon_app spdlog::spdlog)
# The harness decodes a DELETE's path with the HTTP layer's own percent_decode.
target_include_directories(fuzz_http PRIVATE ${PROJECT_SOURCE_DIR}/daemon/api/src)
