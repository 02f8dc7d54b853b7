# dirtflow_benchmark(<target> SOURCES ... LIBS ...)
function(dirtflow_benchmark target)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${target} ${ARG_SOURCES})
  target_link_libraries(${target} PRIVATE ${ARG_LIBS} benchmark::benchmark benchmark::benchmark_main)
endfunction()

# Stage benchmarks by convention: benchmarks/stages/<stage>[_<what>]_benchmark.cpp.
file(GLOB stage_benchmarks CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/stages/*_benchmark.cpp)
foreach(src ${stage_benchmarks})
  get_filename_component(stem ${src} NAME_WE)
  string(REGEX REPLACE "_benchmark$" "" stage_stem ${stem})
  dirtflow_stage_for_stem(${stage_stem} stage_lib)
  if(NOT stage_lib)
    continue()
  endif()
  dirtflow_benchmark(${stem} SOURCES ${src} LIBS ${stage_lib})
endforeach()

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/core/CMakeLists.txt)
  add_subdirectory(core)
endif()

# Whole-graph throughput on frames replayed from memory.
if(TARGET dirtflow_stage_synth)
  dirtflow_benchmark(pipeline_benchmark SOURCES pipeline_benchmark.cpp LIBS dirtflow::core dirtflow::stage_synth)
  target_compile_definitions(pipeline_benchmark PRIVATE
    DIRTFLOW_PLUGIN_DIR="${DIRTFLOW_PLUGIN_OUTPUT_DIR}" DIRTFLOW_GRAPH_DIR="${PROJECT_SOURCE_DIR}/graphs")
  get_property(all_plugins GLOBAL PROPERTY DIRTFLOW_PLUGINS)
  add_dependencies(pipeline_benchmark ${all_plugins})
  if(DIRTFLOW_SCALABLE_MALLOC)
    target_link_libraries(pipeline_benchmark PRIVATE TBB::tbbmalloc_proxy)
  endif()
endif()

# The ROS node under a live 30 Hz stream (run_ros_node_benchmark.sh starts roscore and the node).
if(TARGET dirtflow_plugin_ros)
  dirtflow_benchmark(ros_node_benchmark SOURCES ros/ros_node_benchmark.cpp
    LIBS dirtflow::stage_io dirtflow::stage_synth dirtflow_ros_msgs ${DIRTFLOW_ROS_LIBRARIES})
  set_target_properties(ros_node_benchmark PROPERTIES CXX_STANDARD 17 CXX_STANDARD_REQUIRED ON)
  add_dependencies(ros_node_benchmark dirtflow dirtflow_plugin_ros)
endif()

# A synthetic scene as a bz2 bag, for the eval study's read-once measurement
# (benchmarks/results/eval_shards/measure_read_once.sh).
if(TARGET dirtflow_stage_io AND TARGET dirtflow_stage_synth)
  add_executable(make_eval_bag eval/make_eval_bag.cpp)
  target_link_libraries(make_eval_bag PRIVATE dirtflow::stage_io dirtflow::stage_synth)
endif()
