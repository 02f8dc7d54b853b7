dirtflow_plugin(normalise SOURCES normalise_plugin.cpp
  DEPS dirtflow_plugin_common dirtflow::stage_normalise dirtflow::stage_warp)
