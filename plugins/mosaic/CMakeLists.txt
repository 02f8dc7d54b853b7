dirtflow_plugin(mosaic SOURCES mosaic_plugin.cpp
  DEPS dirtflow_plugin_common dirtflow::stage_mosaic dirtflow::stage_warp)
