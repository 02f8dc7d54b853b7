dirtflow_plugin(segmentation SOURCES segmentation_plugin.cpp
  DEPS dirtflow_plugin_common dirtflow::stage_segmentation)
