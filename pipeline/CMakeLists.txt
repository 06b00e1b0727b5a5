# horizon_pipeline: pure image processing on OpenCV and the standard library,
# plus nlohmann-json and libcrypto (sha256) in its io (formats) module.
# It knows nothing of hardware or the daemon.
file(GLOB_RECURSE HORIZON_PIPELINE_SOURCES CONFIGURE_DEPENDS src/*.cpp)
add_library(horizon_pipeline ${HORIZON_PIPELINE_SOURCES})
target_include_directories(horizon_pipeline PUBLIC include)
target_link_libraries(horizon_pipeline
  PUBLIC opencv_core opencv_imgproc opencv_imgcodecs opencv_calib3d nlohmann_json::nlohmann_json
  PRIVATE OpenSSL::Crypto Threads::Threads horizon_warnings)

# -O3 lets GCC vectorise the per-pixel loops (RelWithDebInfo otherwise builds
# with -O2): the integration baseline's passes and sweeps here, the loops over
# the eight lamps below. Only for those files: GCC 12 gives false -Wrestrict
# warnings in <string> at -O3.
set_source_files_properties(src/integrate.cpp src/height_horizons.cpp PROPERTIES
  COMPILE_OPTIONS "$<$<CONFIG:RelWithDebInfo,Release>:-O3>")

# Shadow detection's first pass, the reference correction and the normals
# compute every pixel's lamp direction (a square root and divides) in
# branch-free loops (src/lamp_rows.hpp); -fno-math-errno lets GCC vectorise
# their sqrt (errno is never read; no result changes).
set_source_files_properties(src/shadow_first_pass.cpp src/reference.cpp src/normals.cpp
                            src/normals_batch.cpp
                            PROPERTIES
  COMPILE_OPTIONS "$<$<CONFIG:RelWithDebInfo,Release>:-O3;-fno-math-errno>")
