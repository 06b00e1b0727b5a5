# horizon_config: the rig configuration schema, parsed and strictly validated.
file(GLOB_RECURSE HORIZON_CONFIG_SOURCES CONFIGURE_DEPENDS src/*.cpp)
add_library(horizon_config ${HORIZON_CONFIG_SOURCES})
target_include_directories(horizon_config PUBLIC include)
target_link_libraries(horizon_config PUBLIC nlohmann_json::nlohmann_json PRIVATE horizon_json horizon_warnings)
