# One folder per stage; each has its own CMakeLists.txt calling dirtflow_stage().
add_subdirectory(common)
file(GLOB stage_dirs LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(dir ${stage_dirs})
  get_filename_component(stage ${dir} NAME)
  if(IS_DIRECTORY ${dir} AND EXISTS ${dir}/CMakeLists.txt AND NOT stage STREQUAL "common")
    add_subdirectory(${stage})
  endif()
endforeach()
