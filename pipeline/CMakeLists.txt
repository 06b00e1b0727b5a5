# horizon_pipeline: pure image processing on OpenCV and the standard library,
# plus nlohmann-json and libcrypto (sha256) in its io (formats) module.
# It knows nothing of hardware or the daemon.
file(GLOB_RECURSE HORIZON_PIPELINE_SOURCES CONFIGURE_DEPENDS src/*.cpp)
add_library(horizon_pipeline ${HORIZON_PIPELINE_SOURCES})
target_include_directories(horizon_pipeline PUBLIC include)
target_link_libraries(horizon_pipeline
  PUBLIC opencv_core opencv_imgproc opencv_imgcodecs opencv_calib3d nlohmann_json::nlohmann_json
  PRIVATE OpenSSL::Crypto Threads::Threads horizon_warnings)

# The per-pixel loops over the eight lamps are where the pipeline's time goes;
# -O3 lets GCC vectorise them (RelWithDebInfo otherwise builds with -O2), and the
# integration baseline's per-pixel passes and sweeps. Only for those files:
# GCC 12 gives false -Wrestrict warnings in <string> at -O3.
set_source_files_properties(src/normals.cpp src/reference.cpp
                            src/integrate.cpp src/height_horizons.cpp PROPERTIES
  COMPILE_OPTIONS "$<$<CONFIG:RelWithDebInfo,Release>:-O3>")

# Shadow detection's first pass computes every pixel's lamp direction (a
# square root and three divides) in a branch-free loop; -fno-math-errno lets
# GCC vectorise its sqrt (errno is never read; no result changes).
set_source_files_properties(src/shadow_first_pass.cpp PROPERTIES
  COMPILE_OPTIONS "$<$<CONFIG:RelWithDebInfo,Release>:-O3;-fno-math-errno>")
