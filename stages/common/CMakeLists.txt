# Plain data types shared between stages (header-only).
add_library(dirtflow_stage_common INTERFACE)
add_library(dirtflow::stage_common ALIAS dirtflow_stage_common)
target_include_directories(dirtflow_stage_common INTERFACE ${PROJECT_SOURCE_DIR}/stages)
target_link_libraries(dirtflow_stage_common INTERFACE dirtflow_types dirtflow_thirdparty)
