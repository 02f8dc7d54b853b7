dirtflow_plugin(dirt_map SOURCES dirt_map_plugin.cpp
  DEPS dirtflow_plugin_common dirtflow::stage_dirt_map dirtflow::stage_warp dirtflow::stage_segmentation)
