dirtflow_plugin(debug SOURCES frame_debug_writer.cpp
  DEPS dirtflow_plugin_common dirtflow::stage_threshold dirtflow::stage_warp)
