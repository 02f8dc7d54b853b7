dirtflow_plugin(threshold SOURCES threshold_plugin.cpp
  DEPS dirtflow_plugin_common dirtflow::stage_threshold dirtflow::stage_warp)
