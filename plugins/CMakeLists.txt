# One folder per plugin; each has its own CMakeLists.txt calling dirtflow_plugin().
# DIRTFLOW_SKIP_PLUGINS (a ;-list) leaves plugin folders out of this build, for
# working on one part of the tree while another is half-written.
set(DIRTFLOW_SKIP_PLUGINS "" CACHE STRING "Plugin folders not to build")
add_subdirectory(common)
file(GLOB plugin_dirs LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(dir ${plugin_dirs})
  if(IS_DIRECTORY ${dir} AND EXISTS ${dir}/CMakeLists.txt AND NOT dir MATCHES "/common$")
    get_filename_component(plugin ${dir} NAME)
    if(plugin IN_LIST DIRTFLOW_SKIP_PLUGINS)
      continue()
    endif()
    add_subdirectory(${plugin})
  endif()
endforeach()
