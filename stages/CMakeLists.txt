# One folder per stage; each has its own CMakeLists.txt calling dirtflow_stage().
# DIRTFLOW_STAGES (a ;-list) restricts the build to some stages, for working on
# one part of the tree while another is half-written; empty = every stage.
set(DIRTFLOW_STAGES "" CACHE STRING "Stages to build (empty = all)")
add_subdirectory(common)
file(GLOB stage_dirs LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(dir ${stage_dirs})
  get_filename_component(stage ${dir} NAME)
  if(IS_DIRECTORY ${dir} AND EXISTS ${dir}/CMakeLists.txt AND NOT stage STREQUAL "common")
    if(DIRTFLOW_STAGES AND NOT stage IN_LIST DIRTFLOW_STAGES)
      continue()
    endif()
    add_subdirectory(${stage})
  endif()
endforeach()
