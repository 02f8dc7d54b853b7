# The plot script is embedded into the plugin so `dirtflow eval` can write it next to its
# results wherever the plugin is installed.
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/plot_eval.py DIRTFLOW_PLOT_SCRIPT)
configure_file(${CMAKE_CURRENT_SOURCE_DIR}/plot_script.cpp.in
  ${CMAKE_CURRENT_BINARY_DIR}/plot_script.cpp @ONLY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS plot_eval.py plot_script.cpp.in)
dirtflow_plugin(eval
  SOURCES multi_threshold_map_plugin.cpp eval_command.cpp ${CMAKE_CURRENT_BINARY_DIR}/plot_script.cpp
  DEPS dirtflow_plugin_common dirtflow::stage_eval dirtflow::stage_threshold dirtflow::stage_dirt_map
       dirtflow::stage_warp dirtflow::stage_segmentation dirtflow::stage_mosaic dirtflow::stage_io
       dirtflow::stage_synth CLI11::CLI11)
# The photo floor catalogue's default location: this source tree.
target_compile_definitions(dirtflow_plugin_eval PRIVATE DIRTFLOW_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  DIRTFLOW_VERSION="${PROJECT_VERSION}")  # part of a sharded study's identity
target_include_directories(dirtflow_plugin_eval PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
