dirtflow_plugin(warp SOURCES warp_plugin.cpp
  DEPS dirtflow_plugin_common dirtflow::stage_warp dirtflow::stage_segmentation)
