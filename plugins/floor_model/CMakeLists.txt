dirtflow_plugin(floor_model SOURCES floor_model_plugin.cpp
  DEPS dirtflow_plugin_common dirtflow::stage_floor_model dirtflow::stage_fusion dirtflow::stage_warp)
