dirtflow_plugin(hough_mask SOURCES hough_mask_plugin.cpp
  DEPS dirtflow_plugin_common dirtflow::stage_hough_mask dirtflow::stage_warp)
