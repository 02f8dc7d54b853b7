dirtflow_plugin(thin_structure SOURCES thin_structure_plugin.cpp
  DEPS dirtflow_plugin_common dirtflow::stage_thin_structure dirtflow::stage_warp)
