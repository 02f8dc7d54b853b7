# Plain data types carried in frames and used by stages (header-only).
add_library(dirtflow_types INTERFACE)
target_include_directories(dirtflow_types INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(dirtflow_types INTERFACE dirtflow_thirdparty)
