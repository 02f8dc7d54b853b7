# Helper functions shared by every layer. Conventions:
#   stages/<name>/            -> library  dirtflow_stage_<name>   (alias dirtflow::stage_<name>)
#   plugins/<name>/           -> module   dirtflow_plugin_<name>  (build/plugins/libdirtflow_<name>.so)
#   tests/stages/<name>_test.cpp           links dirtflow_stage_<name>
#   benchmarks/stages/<name>_benchmark.cpp links dirtflow_stage_<name>

# Third-party headers are SYSTEM includes so their warnings do not bury ours.
add_library(dirtflow_thirdparty INTERFACE)
target_include_directories(dirtflow_thirdparty SYSTEM INTERFACE
  ${EIGEN3_INCLUDE_DIR} ${OpenCV_INCLUDE_DIRS})
target_link_libraries(dirtflow_thirdparty INTERFACE ${OpenCV_LIBS})

# PCL only for the stages that need it (its headers are slow to compile).
add_library(dirtflow_pcl INTERFACE)
target_include_directories(dirtflow_pcl SYSTEM INTERFACE ${PCL_INCLUDE_DIRS})
target_link_libraries(dirtflow_pcl INTERFACE ${PCL_LIBRARIES})
target_compile_definitions(dirtflow_pcl INTERFACE ${PCL_DEFINITIONS})

# dirtflow_stage(<name> SOURCES <files...> [DEPS <targets...>])
function(dirtflow_stage name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  set(target dirtflow_stage_${name})
  add_library(${target} STATIC ${ARG_SOURCES})
  add_library(dirtflow::stage_${name} ALIAS ${target})
  target_include_directories(${target} PUBLIC ${PROJECT_SOURCE_DIR}/stages)
  target_link_libraries(${target} PUBLIC dirtflow_types dirtflow_thirdparty ${ARG_DEPS})
endfunction()

# dirtflow_plugin(<name> SOURCES <files...> [DEPS <targets...>]): one file for the tree and for
# plugins built against an installed dirtflow.
include(${CMAKE_CURRENT_LIST_DIR}/dirtflowPlugin.cmake)

# Longest stage name that prefixes `stem` ("saliency_reference" -> "saliency").
function(dirtflow_stage_for_stem stem out)
  set(candidate ${stem})
  while(candidate)
    if(TARGET dirtflow_stage_${candidate})
      set(${out} dirtflow_stage_${candidate} PARENT_SCOPE)
      return()
    endif()
    string(FIND ${candidate} "_" pos REVERSE)
    if(pos LESS 0)
      break()
    endif()
    string(SUBSTRING ${candidate} 0 ${pos} candidate)
  endwhile()
  if(DIRTFLOW_STAGES)
    set(${out} "" PARENT_SCOPE)  # stage left out of this build on purpose
    return()
  endif()
  message(FATAL_ERROR "tests/benchmarks: no stage library matches '${stem}'")
endfunction()
