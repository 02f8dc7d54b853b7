dirtflow_plugin(saliency SOURCES saliency_plugin.cpp
  DEPS dirtflow_plugin_common dirtflow::stage_saliency dirtflow::stage_normalise dirtflow::stage_warp)
