# horizon_json: parsing JSON text from files and requests with limits (nesting
# depth, number range) and errors a technician can read. It depends on
# nlohmann-json only, so every part (config, pipeline, drivers, daemon, tools)
# may use it without breaking the dependency directions (DESIGN.md).
add_library(horizon_json src/bounded_parse.cpp src/failure.cpp)
target_include_directories(horizon_json PUBLIC include)
target_link_libraries(horizon_json PUBLIC nlohmann_json::nlohmann_json PRIVATE horizon_warnings)
