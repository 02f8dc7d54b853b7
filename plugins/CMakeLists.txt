# One folder per plugin; each has its own CMakeLists.txt calling dirtflow_plugin().
add_subdirectory(common)
file(GLOB plugin_dirs LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(dir ${plugin_dirs})
  if(IS_DIRECTORY ${dir} AND EXISTS ${dir}/CMakeLists.txt AND NOT dir MATCHES "/common$")
    get_filename_component(plugin ${dir} NAME)
    add_subdirectory(${plugin})
  endif()
endforeach()
