# horizon_pipeline: pure image processing on OpenCV and the standard library,
# plus nlohmann-json (through horizon_json, which depends on nothing else) and
# libcrypto (sha256) in its io (formats) module.
# It knows nothing of hardware or the daemon.

# The io (formats) module on its own: reading and writing session and maps
# folders needs none of the image processing, so the fuzz targets of
# session.json and maps.json (tests/fuzz) build only this.
file(GLOB_RECURSE HORIZON_PIPELINE_IO_SOURCES CONFIGURE_DEPENDS src/io/*.cpp)
add_library(horizon_pipeline_io ${HORIZON_PIPELINE_IO_SOURCES})
target_include_directories(horizon_pipeline_io PUBLIC include)
target_link_libraries(horizon_pipeline_io
  PUBLIC opencv_core opencv_imgproc opencv_imgcodecs nlohmann_json::nlohmann_json
  PRIVATE OpenSSL::Crypto horizon_json horizon_warnings)

file(GLOB_RECURSE HORIZON_PIPELINE_SOURCES CONFIGURE_DEPENDS src/*.cpp)
list(FILTER HORIZON_PIPELINE_SOURCES EXCLUDE REGEX "/src/io/")
# The normals' batch kernels have an AVX2 build on x86-64, chosen at run time
# when the CPU has it (src/normals_batch.cpp); elsewhere only the baseline.
if(CMAKE_SYSTEM_PROCESSOR MATCHES "^(x86_64|AMD64|amd64)$")
  set(HORIZON_AVX2_KERNELS ON)
else()
  list(FILTER HORIZON_PIPELINE_SOURCES EXCLUDE REGEX "normals_batch_avx2\\.cpp$")
endif()
add_library(horizon_pipeline ${HORIZON_PIPELINE_SOURCES})
target_include_directories(horizon_pipeline PUBLIC include)
target_link_libraries(horizon_pipeline
  PUBLIC horizon_pipeline_io opencv_core opencv_imgproc opencv_imgcodecs opencv_calib3d
         nlohmann_json::nlohmann_json
  PRIVATE Threads::Threads horizon_warnings)

# -O3 lets GCC vectorise the per-pixel loops (RelWithDebInfo otherwise builds
# with -O2): the integration baseline's passes and sweeps here, the loops over
# the eight lamps below. Only for those files: GCC 12 gives false -Wrestrict
# warnings in <string> at -O3.
set_source_files_properties(src/integrate.cpp src/height_horizons.cpp src/poisson_dct.cpp
                            src/normal_slopes.cpp src/height_field.cpp PROPERTIES
  COMPILE_OPTIONS "$<$<CONFIG:RelWithDebInfo,Release>:-O3>")

# Shadow detection's first pass, the reference correction and the normals
# compute every pixel's lamp direction (a square root and divides) in
# branch-free loops (src/lamp_rows.hpp); -fno-math-errno lets GCC vectorise
# their sqrt (errno is never read; no result changes).
set_source_files_properties(src/shadow_first_pass.cpp src/reference.cpp src/normals.cpp
                            PROPERTIES
  COMPILE_OPTIONS "$<$<CONFIG:RelWithDebInfo,Release>:-O3;-fno-math-errno>")
# The normals' batch kernels, likewise, and never contracted into FMA (GCC's
# default -ffp-contract=fast does on any target with FMA: x86-64-v3, aarch64):
# the baseline and the AVX2 build must give the same floats.
set_source_files_properties(src/normals_batch.cpp src/normals_batch_avx2.cpp PROPERTIES
  COMPILE_OPTIONS "-ffp-contract=off;$<$<CONFIG:RelWithDebInfo,Release>:-O3;-fno-math-errno>")
if(HORIZON_AVX2_KERNELS)
  # On its own, never in a unity batch: nothing else may be built with AVX2.
  set_property(SOURCE src/normals_batch_avx2.cpp APPEND PROPERTY COMPILE_OPTIONS -mavx2)
  set_property(SOURCE src/normals_batch_avx2.cpp PROPERTY SKIP_UNITY_BUILD_INCLUSION ON)
  set_property(SOURCE src/normals_batch.cpp APPEND PROPERTY COMPILE_DEFINITIONS
               HORIZON_AVX2_KERNELS)
endif()
