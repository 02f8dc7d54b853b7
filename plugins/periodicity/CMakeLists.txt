dirtflow_plugin(periodicity SOURCES periodicity_plugin.cpp
  DEPS dirtflow_plugin_common dirtflow::stage_periodicity dirtflow::stage_warp)
