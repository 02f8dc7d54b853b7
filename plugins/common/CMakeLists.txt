# Shared by every plugin adapter: slot declarations and small helpers.
add_library(dirtflow_plugin_common INTERFACE)
target_include_directories(dirtflow_plugin_common INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(dirtflow_plugin_common INTERFACE dirtflow::core dirtflow::stage_common TBB::tbb)
