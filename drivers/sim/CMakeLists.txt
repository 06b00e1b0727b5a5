# horizon_sim: the simulated bench, a physical model of the rig. It depends on
# OpenCV and nlohmann-json only (with horizon_json, the bounded parser, which
# depends on nothing else; never on pipeline/): it is the independent
# ground truth the pipeline is measured against.
file(GLOB_RECURSE HORIZON_SIM_SOURCES CONFIGURE_DEPENDS src/*.cpp)
if(HORIZON_SIM_SOURCES)
  add_library(horizon_sim ${HORIZON_SIM_SOURCES})
  target_include_directories(horizon_sim PUBLIC include)
  target_link_libraries(horizon_sim
    PUBLIC horizon_driver_api opencv_core opencv_imgproc nlohmann_json::nlohmann_json
    PRIVATE opencv_imgcodecs Threads::Threads horizon_json horizon_warnings)
endif()
