# What a rig config means for a session manifest: the one mapping from the
# config's camera settings onto the session's, shared by horizond (which
# captures with the config) and the offline tools (which synthesise a session
# from it). Neither config nor the pipeline may know the other, so it lives
# here, between them.
add_library(horizon_rig_session INTERFACE)
target_include_directories(horizon_rig_session INTERFACE include)
target_link_libraries(horizon_rig_session INTERFACE horizon_config horizon_pipeline)
