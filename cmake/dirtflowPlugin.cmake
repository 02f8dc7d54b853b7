# dirtflow_plugin(<name> SOURCES <files...> [DEPS <targets...>])
#
# A plugin is a MODULE library loaded with dlopen, named libdirtflow_<name>.so; it links the core
# shared library (which owns every type crossing the boundary) and keeps its own symbols hidden,
# so two plugins never resolve to each other's internals. The same function serves the project's
# own plugins (cmake/dirtflow.cmake includes this file) and plugins built against an installed
# dirtflow (dirtflowConfig.cmake includes it), so both are built the one way.
# DIRTFLOW_PLUGIN_OUTPUT_DIR, when set, is where the library is written (build/plugins in the tree).
function(dirtflow_plugin name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  set(target dirtflow_plugin_${name})
  add_library(${target} MODULE ${ARG_SOURCES})
  set_target_properties(${target} PROPERTIES
    OUTPUT_NAME dirtflow_${name}
    CXX_VISIBILITY_PRESET hidden
    VISIBILITY_INLINES_HIDDEN ON)
  if(DIRTFLOW_PLUGIN_OUTPUT_DIR)
    set_target_properties(${target} PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${DIRTFLOW_PLUGIN_OUTPUT_DIR})
  endif()
  target_link_libraries(${target} PRIVATE dirtflow::core ${ARG_DEPS})
  set_property(GLOBAL APPEND PROPERTY DIRTFLOW_PLUGINS ${target})
endfunction()
